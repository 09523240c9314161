// Campaigns whose windows grow, whose stores are pruned after merging, and whose folders were
// made before the window left the run identity (identity version 1), through the executable.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <tuple>

#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/schema/run_spec.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using test_support::campaign_text;
using test_support::contains;
using test_support::raw_execute;
using test_support::scalar;
using test_support::spinshear;
using test_support::table_rows;
using test_support::TempDir;
namespace fs = std::filesystem;

const std::string kGrid = "[grid]\nnu = [0.5, 0.7]\n";
// The bookkeeping of sessions and clocks: all that may differ between a grown run and the run
// made in one go (besides run_segments, which records the growth).
const std::vector<std::string> kBookkeeping = {
    "sessions",     "wall_seconds", "cpu_seconds",
    "code_version", "host",         "started_at",
    "finished_at",  "saved_at",     "particle_steps_per_second"};

std::vector<std::string> physics_of(const fs::path& database) {
  std::vector<std::string> all;
  for (const char* table : {"runs", "summaries", "run_results", "samples", "collisions",
                            "pair_distribution", "profiles", "snapshots"}) {
    all.push_back(std::string("-- ") + table);
    for (auto& row : table_rows(database, table, kBookkeeping)) all.push_back(std::move(row));
  }
  return all;
}

void run_ok(const fs::path& file, const fs::path& scratch, const std::string& more = "") {
  const auto r = spinshear("run " + file.string() + " --jobs 2 " + more, scratch);
  ASSERT_EQ(r.exit_code, 0) << r.all();
}

// campaign_text's campaign with the collisions' energy books, as every run had them while they
// were on by default (identity version 1 included).
std::string booked_campaign_text(const std::string& name, double measure_strain) {
  std::string text = campaign_text(name, measure_strain, kGrid);
  const std::string line = "record = { collisions = true, samples = true, gr = true }";
  const std::size_t at = text.find(line);
  EXPECT_NE(at, std::string::npos) << text;
  if (at != std::string::npos)
    text.replace(
        at, line.size(),
        "record = { collisions = true, samples = true, gr = true, collision_books = true }");
  return text;
}

TEST(GrowingCampaigns, ARaisedWindowGrowsTheRunsInTheirFoldersAndTheMergedDatabaseFollows) {
  TempDir tmp;
  const auto file = tmp.path() / "g.toml";
  test_support::write_text(file, campaign_text("g", 0.5, kGrid));
  run_ok(file, tmp.path());
  const CampaignDir dir(tmp.path() / "g.runs");
  const std::vector<std::string> ids = dir.run_ids();
  ASSERT_EQ(ids.size(), 2u);

  test_support::write_text(file, campaign_text("g", 1.0, kGrid));
  const auto status = spinshear("status " + file.string(), tmp.path());
  EXPECT_TRUE(contains(status.out, "grows from its final state")) << status.all();
  const auto grown = spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(grown.exit_code, 0) << grown.all();
  EXPECT_TRUE(contains(grown.err, "grows from its final state")) << grown.all();
  EXPECT_EQ(dir.run_ids(), ids) << "the runs keep their ids and folders";
  for (const auto& id : ids)
    EXPECT_EQ(scalar(dir.store(id), "SELECT count(*) FROM run_segments"), "2");

  // The same campaign at the longer window in one go: the same rows, store by store and merged.
  const auto once = tmp.path() / "once.toml";
  test_support::write_text(once, campaign_text("g", 1.0, kGrid));
  run_ok(once, tmp.path());
  const CampaignDir once_dir(tmp.path() / "once.runs");
  EXPECT_EQ(once_dir.run_ids(), ids);
  for (const auto& id : ids)
    EXPECT_EQ(physics_of(dir.store(id)), physics_of(once_dir.store(id))) << id;
  EXPECT_EQ(physics_of(dir.campaign_db()), physics_of(once_dir.campaign_db()));
}

TEST(GrowingCampaigns, PrunedStoresStayCompleteNeverAnUnfinishedOneAndCannotGrow) {
  TempDir tmp;
  const auto file = tmp.path() / "p.toml";
  test_support::write_text(file, campaign_text("p", 0.5, kGrid));
  run_ok(file, tmp.path());
  const CampaignDir dir(tmp.path() / "p.runs");
  const std::vector<std::string> ids = dir.run_ids();
  ASSERT_EQ(ids.size(), 2u);
  // One store shows an unfinished run: merge leaves it out and prune never touches it.
  raw_execute(dir.store(ids[1]), "UPDATE runs SET status = 'interrupted'");
  const auto merged = spinshear("merge " + dir.root().string() + " --prune", tmp.path());
  ASSERT_EQ(merged.exit_code, 0) << merged.all();
  EXPECT_TRUE(contains(merged.out, "pruned 1 run store")) << merged.out;
  EXPECT_FALSE(fs::exists(dir.store(ids[0])));
  EXPECT_TRUE(fs::exists(dir.pruned_file(ids[0])));
  EXPECT_TRUE(fs::exists(dir.store(ids[1])));
  EXPECT_FALSE(fs::exists(dir.pruned_file(ids[1])));
  raw_execute(dir.store(ids[1]), "UPDATE runs SET status = 'complete'");
  const auto again = spinshear("merge " + dir.root().string() + " --prune", tmp.path());
  EXPECT_TRUE(contains(again.out, "pruned 1 run store")) << again.out;
  const auto rows = physics_of(dir.campaign_db());

  // Both complete, nothing redone, the database untouched.
  const auto rerun = spinshear("run " + file.string(), tmp.path());
  ASSERT_EQ(rerun.exit_code, 0) << rerun.all();
  EXPECT_TRUE(contains(rerun.err, "all 2 runs are complete")) << rerun.all();
  const auto status = spinshear("status " + file.string(), tmp.path());
  EXPECT_TRUE(contains(status.out, "store pruned")) << status.out;
  EXPECT_EQ(physics_of(dir.campaign_db()), rows);
  for (const auto& id : ids) EXPECT_FALSE(fs::exists(dir.store(id)));

  // A longer window: a pruned run cannot grow; it says so and is redone from the start, and
  // the merge then replaces its copy.
  test_support::write_text(file, campaign_text("p", 1.0, kGrid));
  const auto redone = spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(redone.exit_code, 0) << redone.all();
  EXPECT_TRUE(contains(redone.err, "a pruned run cannot grow, so it is redone from the start"))
      << redone.all();
  for (const auto& id : ids) {
    EXPECT_EQ(test_support::store_row(dir.store(id)).status, "complete");
    EXPECT_EQ(scalar(dir.store(id), "SELECT count(*) FROM run_segments"), "1");
    EXPECT_FALSE(fs::exists(dir.pruned_file(id)));
  }
  EXPECT_EQ(scalar(dir.campaign_db(), "SELECT count(*), min(measure_steps) FROM runs"), "2|100000");
}

// A pruned folder moved elsewhere (rsync from the cluster to a laptop) still reads: pruned.txt
// names the database relative to the folder, and one written before with an absolute name that
// is gone is found under the same name in the folder.
TEST(GrowingCampaigns, APrunedFolderThatMovedStillReadsCompleteAndRedoesNothing) {
  TempDir tmp;
  const auto file = tmp.path() / "m.toml";
  test_support::write_text(file, campaign_text("m", 0.5, kGrid));
  run_ok(file, tmp.path());
  const auto pruned =
      spinshear("merge " + (tmp.path() / "m.runs").string() + " --prune", tmp.path());
  ASSERT_EQ(pruned.exit_code, 0) << pruned.all();
  const CampaignDir before(tmp.path() / "m.runs");
  const std::vector<std::string> ids = before.run_ids();
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(test_support::read_text(before.pruned_file(ids[0])).substr(0, 25),
            "database campaign.sqlite\n");
  // The second as an older spinshear wrote it: an absolute name.
  std::string old_text = test_support::read_text(before.pruned_file(ids[1]));
  old_text.replace(0, old_text.find('\n'), "database " + before.campaign_db().string());
  test_support::write_text(before.pruned_file(ids[1]), old_text);
  const auto rows = physics_of(before.campaign_db());

  fs::rename(tmp.path() / "m.runs", tmp.path() / "moved");
  const CampaignDir dir(tmp.path() / "moved");
  const auto status = spinshear("status " + dir.root().string(), tmp.path());
  ASSERT_EQ(status.exit_code, 0) << status.all();
  EXPECT_TRUE(contains(status.out, "2 runs: 2 done")) << status.out;
  EXPECT_FALSE(contains(status.out, "redone")) << status.out;
  EXPECT_TRUE(contains(status.out, "store pruned")) << status.out;
  const auto tables = spinshear(
      "tables " + dir.root().string() + " --out " + (tmp.path() / "t").string(), tmp.path());
  ASSERT_EQ(tables.exit_code, 0) << tables.all();
  EXPECT_TRUE(fs::exists(tmp.path() / "t" / "runs.csv"));
  EXPECT_EQ(physics_of(dir.campaign_db()), rows);
}

// What spinshear made before schema version 5 (d223419): stores of version 4 whose canonical
// text holds the window, in folders named by the hash of that text, without a final state.
void make_identity_version_1(const CampaignDir& dir, const Campaign& campaign) {
  for (const PlannedRun& run : campaign.runs) {
    const fs::path folder = dir.run_dir(run.spec.id());
    raw_execute(folder / "run.sqlite",
                "UPDATE runs SET run_id = '" + run.spec.legacy_id() + "', canonical = '" +
                    run.spec.legacy_canonical() +
                    "'; DELETE FROM checkpoints; DROP TABLE run_segments; "
                    // version 11 undone: the collision sums go
                    "DROP TABLE collision_sums; DROP TABLE collision_angle_sums; "
                    "DROP TABLE collision_block_sums; DROP TABLE collision_block_interference; "
                    "DROP TABLE collision_roughness_cells; "
                    // version 10 undone: the checkpoint checksum goes
                    "ALTER TABLE checkpoints DROP COLUMN engine_state_crc32c; "
                    // versions 12 and 8 undone: the compact collision rows and their trigger go
                    // (this test reads none)
                    "DROP VIEW collision_roughness_by_angle; DROP VIEW collision_roughness_by_run; "
                    "DROP VIEW collisions_derived; DROP VIEW collisions; DROP TRIGGER "
                    "collision_rows_of_a_deleted_run; DROP TABLE collision_rows; "
                    "DROP TABLE collision_ranges; DROP TABLE roughness_by_angle; "
                    "DROP TABLE roughness_by_run; "
                    // version 14 undone (after the views of version 15, which read it)
                    "ALTER TABLE runs DROP COLUMN collision_books; "
                    "ALTER TABLE collision_rows_double RENAME TO collisions; " +
                    // version 13 undone: every sample column stored
                    test_support::kStoreEverySampleColumn +
                    "ALTER TABLE runs DROP COLUMN collision_precision; "
                    "ALTER TABLE checkpoints DROP COLUMN final; "
                    "ALTER TABLE runs DROP COLUMN target_met; "
                    "ALTER TABLE runs DROP COLUMN target_error; "
                    "ALTER TABLE runs DROP COLUMN max_measure_steps; "
                    "ALTER TABLE runs DROP COLUMN cpu_seconds; "
                    "DROP VIEW run_stationarity; DROP TABLE contact_distribution; "
                    "ALTER TABLE summaries DROP COLUMN drift; "
                    "ALTER TABLE summaries DROP COLUMN drift_stderr; "
                    "ALTER TABLE summaries DROP COLUMN drift_z; "
                    "ALTER TABLE summaries DROP COLUMN stationary; "
                    "ALTER TABLE run_results DROP COLUMN g0_window; "
                    "ALTER TABLE run_results DROP COLUMN g0_peak_width; "
                    "ALTER TABLE runs DROP COLUMN warmup_auto; "
                    "ALTER TABLE runs DROP COLUMN max_warmup_steps; "
                    // version 9 undone (after 8, whose rename left its columns in collisions)
                    "DROP TABLE particles; "
                    "ALTER TABLE runs DROP COLUMN normal_law; "
                    "ALTER TABLE runs DROP COLUMN tangential_law; "
                    "ALTER TABLE runs DROP COLUMN tangential_stiffness; "
                    "ALTER TABLE runs DROP COLUMN size_distribution; "
                    "ALTER TABLE collisions DROP COLUMN friction_work; "
                    "ALTER TABLE collisions DROP COLUMN normal_work; "
                    "ALTER TABLE collisions DROP COLUMN spring_energy; PRAGMA user_version = 4;");
    test_support::write_text(folder / "spec.txt", run.spec.legacy_canonical());
    fs::rename(folder, dir.run_dir(run.spec.legacy_id()));
  }
  fs::remove(dir.campaign_db());
}

// The stores of version 1 had the collisions' energy books (they predate the choice): made so
// here, and then asked for by the campaign at today's default, without them.
TEST(LegacyCampaigns, AFolderOfIdentityVersion1IsCompleteAsItWasAndALongerWindowRedoesIt) {
  TempDir tmp;
  const auto file = tmp.path() / "old.toml";
  test_support::write_text(file, booked_campaign_text("old", 0.5));
  run_ok(file, tmp.path());
  const CampaignDir dir(tmp.path() / "old.runs");
  const Campaign campaign = load_campaign(file);
  make_identity_version_1(dir, campaign);
  test_support::write_text(file, campaign_text("old", 0.5, kGrid));
  for (const auto& run : load_campaign(file).runs) {
    ASSERT_FALSE(run.spec.record.collision_books);
    ASSERT_TRUE(fs::exists(dir.store(run.spec.legacy_id()))) << "version 1 had no books' line";
  }
  std::vector<std::string> samples;
  for (const auto& run : campaign.runs)
    samples.push_back(
        scalar(dir.store(run.spec.legacy_id()), "SELECT count(*), sessions FROM samples, runs"));

  const auto rerun = spinshear("run " + file.string(), tmp.path());
  ASSERT_EQ(rerun.exit_code, 0) << rerun.all();
  EXPECT_TRUE(contains(rerun.err, "all 2 runs are complete")) << rerun.all();
  const auto status = spinshear("status " + file.string(), tmp.path());
  EXPECT_TRUE(contains(status.out, "2 done")) << status.out;
  for (std::size_t k = 0; k < campaign.runs.size(); ++k) {
    const std::string id = campaign.runs[k].spec.legacy_id();
    EXPECT_TRUE(contains(status.out, id)) << status.out;
    EXPECT_EQ(scalar(dir.store(id), "SELECT count(*), sessions FROM samples, runs"), samples[k]);
  }
  EXPECT_EQ(scalar(dir.campaign_db(), "SELECT count(*) FROM runs"), "2");

  // A longer window: the old stores cannot grow. status says so and changes nothing; run
  // redoes the runs in folders of their own, moves the old folders aside (nothing is deleted)
  // and the merged database holds each run once, the redone one.
  test_support::write_text(file, campaign_text("old", 1.0, kGrid));
  const auto before = spinshear("status " + file.string(), tmp.path());
  EXPECT_TRUE(contains(before.out, "made by an older spinshear without the final state"))
      << before.all();
  for (const auto& run : campaign.runs) EXPECT_TRUE(fs::exists(dir.store(run.spec.legacy_id())));
  const auto longer = spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(longer.exit_code, 0) << longer.all();
  EXPECT_TRUE(contains(longer.err, "made by an older spinshear without the final state"))
      << longer.all();
  EXPECT_TRUE(contains(longer.err, "is redone from the start over 100000 steps")) << longer.all();
  const Campaign redone = load_campaign(file);
  for (std::size_t k = 0; k < campaign.runs.size(); ++k) {
    const std::string old_id = campaign.runs[k].spec.legacy_id();
    EXPECT_EQ(test_support::store_row(dir.store(redone.runs[k].spec.id())).status, "complete");
    EXPECT_FALSE(fs::exists(dir.run_dir(old_id)));
    EXPECT_TRUE(fs::exists(dir.root() / "superseded" / old_id / "run.sqlite"));
  }
  EXPECT_EQ(scalar(dir.campaign_db(), "SELECT count(*), min(measure_steps) FROM runs"), "2|100000");
  EXPECT_EQ(scalar(dir.campaign_db(),
                   "SELECT count(*) FROM runs WHERE canonical LIKE '%measure_steps=%'"),
            "0");
}

// A campaign run while the collisions' energy books were on by default (its file says so now)
// is complete as it was when its file leaves them to the default: the same folders serve its
// runs, run and status say why, and nothing is redone or merged twice.
TEST(LegacyCampaigns, RunsStoredWithTheEnergyBooksServeTheSameCampaignWithoutThem) {
  TempDir tmp;
  const auto file = tmp.path() / "books.toml";
  test_support::write_text(file, booked_campaign_text("books", 0.5));
  run_ok(file, tmp.path());
  const CampaignDir dir(tmp.path() / "books.runs");
  const std::vector<std::string> ids = dir.run_ids();
  ASSERT_EQ(ids.size(), 2u);

  test_support::write_text(file, campaign_text("books", 0.5, kGrid));
  const Campaign campaign = load_campaign(file);
  for (const auto& run : campaign.runs) {
    EXPECT_FALSE(run.spec.record.collision_books);
    EXPECT_FALSE(fs::exists(dir.run_dir(run.spec.id())));
  }
  const auto status = spinshear("status " + file.string(), tmp.path());
  EXPECT_TRUE(contains(status.out, "2 done")) << status.all();
  EXPECT_TRUE(contains(status.out, "2 runs are stored with the collisions' energy books"))
      << status.all();
  const auto rerun = spinshear("run " + file.string(), tmp.path());
  ASSERT_EQ(rerun.exit_code, 0) << rerun.all();
  EXPECT_TRUE(contains(rerun.err, "all 2 runs are complete")) << rerun.all();
  EXPECT_EQ(dir.run_ids(), ids);
  EXPECT_EQ(scalar(dir.campaign_db(), "SELECT count(*), sum(collision_books) FROM runs"), "2|2");
}

TEST(TargetedCampaigns, StatusShowsARunningRunsErrorsAgainstItsTargets) {
  TempDir tmp;
  const CampaignDir dir(tmp.path() / "t.runs");
  dir.create();
  fs::create_directories(dir.run_dir("0123456789abcdef"));
  std::optional<RunLock> lock = RunLock::try_acquire(dir.lock_file("0123456789abcdef"));
  ASSERT_TRUE(lock);
  lock->describe_holder(4000, "sigma_plus 0.031/0.02, Phi 0.012/0.03 met");
  const RunStatus status = inspect_run(dir, "0123456789abcdef");
  EXPECT_EQ(status.state, RunState::running);
  EXPECT_EQ(status.steps, 4000u);
  EXPECT_TRUE(contains(status.reason(), "target sigma_plus 0.031/0.02, Phi 0.012/0.03 met"))
      << status.reason();
}

TEST(TargetedCampaigns, BothEntryPointsRefuseATargetWithTheSameMessage) {
  TempDir tmp;
  for (const auto& [cli, toml, message] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"--target-error sigmaplus=0.02 --max-measure-strain 2",
            "target_error = { sigmaplus = 0.02 }\nmax_measure_strain = 2.0",
            "did you mean sigma_plus?"},
           {"--target-error sigma_plus=1.5 --max-measure-strain 2",
            "target_error = { sigma_plus = 1.5 }\nmax_measure_strain = 2.0",
            "target_error.sigma_plus must be a relative standard error in (0, 1), got '1.5'"},
           {"--target-error sigma_plus=0.02 --max-measure-strain 0.5",
            "target_error = { sigma_plus = 0.02 }\nmax_measure_strain = 0.5",
            "must be >= the minimum window, measure_strain"},
           {"--target-error sigma_plus=0.02", "target_error = { sigma_plus = 0.02 }",
            "target_error needs max_measure_strain"},
           {"--max-measure-strain 2", "max_measure_strain = 2.0",
            "max_measure_strain is the cap of an error-targeted window: give target_error too"},
           {"--target-error sigma_plus=0.02 --max-measure-strain 1e300",
            "target_error = { sigma_plus = 0.02 }\nmax_measure_strain = 1e300",
            "a window must fit in 2^62"}}) {
    const auto simulate =
        spinshear("simulate --quiet --box 18 --measure-strain 1 " + cli, tmp.path());
    EXPECT_EQ(simulate.exit_code, 2) << cli;
    EXPECT_TRUE(contains(simulate.err, message)) << simulate.err;
    const auto file = tmp.path() / "bad.toml";
    test_support::write_text(
        file, "[campaign]\nseed = 1\n[scene]\nbox = 18.0\nmeasure_strain = 1.0\n" + toml +
                  "\n[grid]\nnu = [0.5]\n");
    const auto plan = spinshear("plan " + file.string() + " --rate 1e6", tmp.path());
    EXPECT_EQ(plan.exit_code, 2) << toml;
    EXPECT_TRUE(contains(plan.err, message)) << plan.err;
    EXPECT_TRUE(contains(plan.err, "bad.toml:")) << plan.err;
  }
}

TEST(TargetedCampaigns, SimulateSaysWhetherTheTargetWasMetInItsTableAndJson) {
  TempDir tmp;
  const std::string scene =
      "simulate --quiet --box 18 --gamma-dot 0.01 --warmup-strain 0.2 --measure-strain 0.2 "
      "--sample-interval 20 --max-measure-strain 0.4 ";
  const auto capped = spinshear(scene + "--target-error sigma_plus=1e-6 --json", tmp.path());
  ASSERT_EQ(capped.exit_code, 0) << capped.all();
  const auto j = nlohmann::json::parse(capped.out);
  EXPECT_FALSE(j["target_met"].get<bool>());
  EXPECT_EQ(j["measured_steps"].get<std::uint64_t>(), 4000u);
  EXPECT_EQ(j["max_measure_steps"].get<std::uint64_t>(), 4000u);
  EXPECT_EQ(j["target_error"].get<std::string>(), "sigma_plus=1e-06");
  const auto table = spinshear(scene + "--target-error sigma_plus=1e-6", tmp.path());
  EXPECT_TRUE(contains(table.out,
                       "target sigma_plus=1e-06: not met, the cap was reached after a "
                       "window of 4000 steps (cap 4000)"))
      << table.out;
  const auto met = spinshear(scene + "--target-error T_t=0.9 --json", tmp.path());
  ASSERT_EQ(met.exit_code, 0) << met.all();
  const auto k = nlohmann::json::parse(met.out);
  EXPECT_TRUE(k["target_met"].get<bool>()) << k["target_progress"];
  EXPECT_LE(k["measured_steps"].get<std::uint64_t>(), 4000u);
  EXPECT_TRUE(contains(k["target_progress"].get<std::string>(), " met")) << k["target_progress"];
}

}  // namespace
}  // namespace spinshear::runner
