// spinshear run and run-one end to end, with small real campaigns: the folder layout, reruns
// that repeat nothing, failures that stop nothing else, a SIGKILL of the whole runner, two
// runners on one folder, SIGTERM, the share of the cores, and the ETA.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/local_backend.hpp"
#include "spinshear/runner/merge_runs.hpp"
#include "spinshear/runner/run_one.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using namespace test_support;

// A scene that validates (nu < 0.9069, box >= 8) but cannot be placed.
const std::string kImpossibleGrid =
    "[[grid]]\nname = \"impossible\"\nnu = 0.85\nmu = 0.3\ngamma_dot = 1e-2\n\n"
    "[[override]]\nwhere = { grid = \"impossible\" }\nset = { box = 8 }\n";

std::int64_t mtime_ns(const fs::path& file) {
  struct stat st {};
  stat(file.c_str(), &st);
  return static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

TEST(RunCommand, RunsEveryRunIntoAFolderThatExplainsItselfThenRepeatsNothing) {
  TempDir tmp;
  const fs::path file = tmp / "quick.toml";
  write_text(file, campaign_text("quick", 2.0, kQuickGrid));
  const Campaign campaign = load_campaign(file);
  ASSERT_EQ(campaign.runs.size(), 3u);

  const test_support::ProcessResult first =
      spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(first.exit_code, 0) << first.all();
  const CampaignDir dir(tmp / "quick.runs");  // the default folder beside the file
  EXPECT_TRUE(fs::exists(dir.root() / "README.txt"));
  EXPECT_EQ(read_text(dir.campaign_copy()), read_text(file));
  std::map<std::string, std::int64_t> mtimes;
  for (const auto& run : campaign.runs) {
    const std::string id = run.id();
    EXPECT_EQ(read_text(dir.spec_file(id)), run.spec.canonical()) << id;
    const StoreRow row = store_row(dir.store(id));
    EXPECT_EQ(row.status, "complete") << id;
    EXPECT_EQ(row.sessions, 1) << id;
    EXPECT_EQ(static_cast<std::uint64_t>(row.steps), run.steps()) << id;
    EXPECT_TRUE(contains(first.err, "run " + id)) << first.err;
    mtimes[id] = mtime_ns(dir.store(id));
  }
  EXPECT_EQ(table_rows(dir.campaign_db(), "runs", {}).size(), 3u);
  EXPECT_TRUE(contains(first.err, "3 of 3 runs complete")) << first.err;

  // Again, and with the campaign renamed and its lists and blocks reordered: the same runs.
  const test_support::ProcessResult second = spinshear("run " + file.string(), tmp.path());
  EXPECT_EQ(second.exit_code, 0) << second.all();
  EXPECT_TRUE(contains(second.err, "all 3 runs are complete")) << second.err;
  EXPECT_TRUE(contains(second.err, "nothing to run")) << second.err;
  const fs::path renamed = tmp / "renamed.toml";
  write_text(renamed,
             campaign_text("another-name", 2.0,
                           "[[grid]]\nname = \"spun\"\nnu = 0.7\nmu = 0.3\ngamma_dot = 1e-2\n"
                           "tau_scaled = 5.0\n\n[[grid]]\nnu = [0.7, 0.5]\nmu = 0.3\n"
                           "gamma_dot = 1e-2\ntau_scaled = 0.0\n"));
  const test_support::ProcessResult third =
      spinshear("run " + renamed.string() + " --dir " + dir.root().string(), tmp.path());
  EXPECT_EQ(third.exit_code, 0) << third.all();
  EXPECT_TRUE(contains(third.err, "nothing to run")) << third.err;
  for (const auto& run : campaign.runs) {
    EXPECT_EQ(store_row(dir.store(run.id())).sessions, 1) << run.id();
    EXPECT_EQ(mtime_ns(dir.store(run.id())), mtimes[run.id()]) << run.id();
  }
}

// merge = false: no database, a closing line that says what a merge would cost, tables of the
// folder; the flags override the key both ways.
TEST(RunCommand, ACampaignThatSaysMergeFalseIsNotMergedAndSaysWhatAMergeWouldCost) {
  TempDir tmp;
  const fs::path file = tmp / "unmerged.toml";
  std::string text = campaign_text("unmerged", 1.0, kQuickGrid);
  text.replace(text.find("seed = 5\n"), 9, "seed = 5\nmerge = false\n");
  write_text(file, text);
  const CampaignDir dir(tmp / "unmerged.runs");

  const test_support::ProcessResult run =
      spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_FALSE(fs::exists(dir.campaign_db()));
  EXPECT_TRUE(contains(run.err, "3 of 3 runs complete")) << run.err;
  EXPECT_TRUE(contains(run.err, "not merged (merge = false in " + file.string() + ")")) << run.err;
  EXPECT_TRUE(contains(
      run.err, "`spinshear merge " + dir.root().string() + "` copies the 3 complete stores ("))
      << run.err;
  EXPECT_TRUE(contains(run.err, "more on disk, in about ")) << run.err;
  // The analysis reads the folder (that it equals the database's: TablesCli.*).
  const test_support::ProcessResult from_folder = spinshear(
      "tables " + dir.root().string() + " --out " + (tmp / "from-folder").string(), tmp.path());
  ASSERT_EQ(from_folder.exit_code, 0) << from_folder.all();
  EXPECT_TRUE(contains(from_folder.err, "3 complete run(s) in 3 file(s)")) << from_folder.err;

  // The flags: --merge and --no-merge exclude each other, --no-merge leaves no database either,
  // --merge merges what is complete.
  const test_support::ProcessResult both =
      spinshear("run " + file.string() + " --merge --no-merge", tmp.path());
  EXPECT_EQ(both.exit_code, 2) << both.all();
  EXPECT_TRUE(contains(both.err, "--no-merge")) << both.err;
  const test_support::ProcessResult skipped =
      spinshear("run " + file.string() + " --no-merge", tmp.path());
  EXPECT_EQ(skipped.exit_code, 0) << skipped.all();
  EXPECT_TRUE(contains(skipped.err, "not merged (--no-merge)")) << skipped.err;
  EXPECT_FALSE(fs::exists(dir.campaign_db()));
  const test_support::ProcessResult merged =
      spinshear("run " + file.string() + " --merge", tmp.path());
  ASSERT_EQ(merged.exit_code, 0) << merged.all();
  EXPECT_TRUE(contains(merged.err, "3 merged now")) << merged.err;
  EXPECT_EQ(table_rows(dir.campaign_db(), "runs", {}).size(), 3u);

  // Without the key the campaign merges, as it always did; plan says which it will be.
  const test_support::ProcessResult plan =
      spinshear("plan " + file.string() + " --rate 1e8 --json", tmp.path());
  ASSERT_EQ(plan.exit_code, 0) << plan.all();
  EXPECT_FALSE(nlohmann::json::parse(plan.out)["disk"]["merge"].get<bool>());
}

TEST(RunCommand, AFailedRunStopsNoOtherAndStatusSaysWhy) {
  TempDir tmp;
  const fs::path file =
      write_campaign(tmp, "failing", 1.0, nu_grid("[0.5, 0.7]") + "\n" + kImpossibleGrid);
  const Campaign campaign = load_campaign(file);
  ASSERT_EQ(campaign.runs.size(), 3u);
  const std::string bad = campaign.runs[2].id();
  ASSERT_EQ(campaign.runs[2].grid, "impossible");

  const test_support::ProcessResult r = spinshear("run " + file.string() + " --jobs 2", tmp.path());
  EXPECT_EQ(r.exit_code, 1) << r.all();
  EXPECT_TRUE(contains(r.err, "FAILED")) << r.err;
  EXPECT_TRUE(contains(r.err, "could not place")) << r.err;
  const CampaignDir dir(tmp / "failing.runs");
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_EQ(store_row(dir.store(campaign.runs[k].id())).status, "complete");
  const StoreRow failed = store_row(dir.store(bad));
  EXPECT_EQ(failed.status, "failed");
  EXPECT_TRUE(contains(failed.error, "could not place")) << failed.error;
  EXPECT_TRUE(contains(read_text(dir.failure_file(bad)), "could not place"));
  EXPECT_EQ(table_rows(dir.campaign_db(), "runs").size(), 2u);

  const auto status = runs_by_id(status_json(dir.root(), tmp.path()));
  EXPECT_EQ(status.at(bad)["state"], "failed");
  EXPECT_TRUE(
      contains(status.at(bad)["reason"].get<std::string>(), "failed: invalid nu: could not place"))
      << status.at(bad);
  const test_support::ProcessResult text = spinshear("status " + file.string(), tmp.path());
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_TRUE(contains(text.out, bad + "  failed")) << text.out;
  EXPECT_TRUE(contains(text.out, "3 runs: 2 done, 0 running, 1 failed, 0 pending")) << text.out;

  // --skip-failed leaves it alone; a plain run tries it again (a second session), the others
  // stay as they are.
  const test_support::ProcessResult skipped =
      spinshear("run " + file.string() + " --skip-failed", tmp.path());
  EXPECT_EQ(skipped.exit_code, 1) << skipped.all();
  EXPECT_TRUE(contains(skipped.err, "nothing to run")) << skipped.err;
  EXPECT_EQ(store_row(dir.store(bad)).sessions, 1);
  const test_support::ProcessResult retried = spinshear("run " + file.string(), tmp.path());
  EXPECT_EQ(retried.exit_code, 1) << retried.all();
  EXPECT_EQ(store_row(dir.store(bad)).sessions, 2);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_EQ(store_row(dir.store(campaign.runs[k].id())).sessions, 1);
}

TEST(RunCommand, AfterASigkillOfTheWholeRunnerNothingFinishedIsRedoneAndTheMergeIsTheSame) {
  TempDir tmp;
  const fs::path file = tmp / "killed.toml";
  // Two short runs (nu = 0.5) and two that take several seconds (nu = 0.7), two at a time.
  write_text(file, campaign_text("killed", 1.0,
                                 "[[grid]]\nnu = [0.5, 0.7]\nmu = 0.3\ngamma_dot = 1e-2\n"
                                 "tau_scaled = [0.0, 5.0]\n\n"
                                 "[[override]]\nwhere = { nu = 0.7 }\n"
                                 "set = { measure_strain = 40.0, box = 16.0 }\n"));
  const Campaign campaign = load_campaign(file);
  ASSERT_EQ(campaign.runs.size(), 4u);
  const CampaignDir dir(tmp / "killed.runs");
  auto complete = [&] {
    std::size_t n = 0;
    for (const auto& run : campaign.runs) n += store_row(dir.store(run.id())).status == "complete";
    return n;
  };
  // A long run started, checkpointed, not complete: seconds of it are left when the kill lands.
  // (The two short runs start together and end close together: the second, seen midway as the
  // first completes, could finish before the kill, leaving no run interrupted; 1 in 47 did so
  // under load.)
  auto long_midway = [&] {
    std::size_t n = 0;
    for (const auto& run : campaign.runs) {
      const StoreRow row = store_row(dir.store(run.id()));
      n += run.spec.scene.nu > 0.6 && row.status != "complete" && row.steps > 0;
    }
    return n;
  };
  {
    Process runner({"run", file.string(), "--jobs", "2"}, tmp.path(), own_group());
    ASSERT_TRUE(wait_until([&] { return complete() >= 1 && long_midway() >= 1; }, 60))
        << runner.err();
    runner.kill_group(SIGKILL);
    EXPECT_EQ(runner.wait().signal, SIGKILL);
  }
  // The runner is gone when wait() returns, its children maybe not yet: a killed run-one holds
  // its run's lock until it has exited (status then rightly says "running"). What follows looks
  // at the runs once every lock is released.
  ASSERT_TRUE(wait_until(
      [&] {
        return std::none_of(campaign.runs.begin(), campaign.runs.end(), [&](const auto& run) {
          return lock_holder(dir.lock_file(run.id())).has_value();
        });
      },
      60));
  // What a finished run holds, to the bit. (Not the file's mtime: a run killed between its
  // last commit and closing the file leaves a WAL, and the next open moves those committed
  // pages into the main file, which changes the mtime but no row.)
  auto content = [](const fs::path& store) {
    std::vector<std::string> rows;
    for (const char* table : {"runs", "summaries", "collisions", "samples"})
      for (std::string& row : table_rows(store, table)) rows.push_back(table + ("|" + row));
    return rows;
  };
  std::map<std::string, std::vector<std::string>> done_before;
  std::set<std::string> interrupted;
  const auto status = runs_by_id(status_json(file, tmp.path()));
  for (const auto& run : campaign.runs) {
    const StoreRow row = store_row(dir.store(run.id()));
    if (row.status == "complete") {
      done_before[run.id()] = content(dir.store(run.id()));
      EXPECT_EQ(status.at(run.id())["state"], "done");
    } else if (row.steps > 0) {
      interrupted.insert(run.id());
      EXPECT_EQ(status.at(run.id())["state"], "pending");
      EXPECT_TRUE(contains(status.at(run.id())["reason"].get<std::string>(),
                           "interrupted at step " + std::to_string(row.steps)))
          << status.at(run.id());
    }
  }
  ASSERT_FALSE(done_before.empty());
  ASSERT_FALSE(interrupted.empty());

  const test_support::ProcessResult resumed =
      spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.all();
  EXPECT_TRUE(contains(resumed.err, "resuming from step")) << resumed.err;
  for (const auto& run : campaign.runs) {
    const StoreRow row = store_row(dir.store(run.id()));
    EXPECT_EQ(row.status, "complete") << run.id();
    if (done_before.contains(run.id())) {
      EXPECT_EQ(row.sessions, 1) << run.id();
      EXPECT_EQ(content(dir.store(run.id())), done_before[run.id()]) << run.id();
    }
    if (interrupted.contains(run.id())) {
      EXPECT_EQ(row.sessions, 2) << run.id();
    }
  }

  // The same campaign without interruption, in another folder: the same merged database.
  const fs::path reference = tmp / "reference.runs";
  const test_support::ProcessResult whole =
      spinshear("run " + file.string() + " --jobs 2 --dir " + reference.string(), tmp.path());
  ASSERT_EQ(whole.exit_code, 0) << whole.all();
  const CampaignDir other(reference);
  const std::vector<std::string> bookkeeping = {
      "status",           "code_version", "host",         "started_at",
      "finished_at",      "sessions",     "wall_seconds", "particle_steps_per_second",
      "neighbour_builds", "cpu_seconds"};
  EXPECT_EQ(table_rows(dir.campaign_db(), "runs", bookkeeping),
            table_rows(other.campaign_db(), "runs", bookkeeping));
  for (const char* table :
       {"collisions", "samples", "summaries", "run_results", "pair_distribution", "profiles"}) {
    const auto a = table_rows(dir.campaign_db(), table);
    const auto b = table_rows(other.campaign_db(), table);
    EXPECT_FALSE(a.empty()) << table;
    EXPECT_EQ(a.size(), b.size()) << table;
    EXPECT_TRUE(a == b) << table << " differs between the resumed and the uninterrupted campaign";
  }
}

TEST(RunCommand, TwoRunnersOnOneFolderRunEveryRunExactlyOnce) {
  TempDir tmp;
  const fs::path file = tmp / "shared.toml";
  write_text(file, campaign_text("shared", 8.0,
                                 "[[grid]]\nnu = [0.5, 0.6]\nmu = [0.3, 0.8]\ngamma_dot = 1e-2\n"));
  const Campaign campaign = load_campaign(file);
  ASSERT_EQ(campaign.runs.size(), 4u);
  Process a({"run", file.string(), "--jobs", "1"}, tmp.path(), own_group());
  Process b({"run", file.string(), "--jobs", "1"}, tmp.path(), own_group());
  const auto a_result = a.wait(), b_result = b.wait();
  EXPECT_EQ(a_result.exit_code, 0) << a_result.err;
  EXPECT_EQ(b_result.exit_code, 0) << b_result.err;
  const CampaignDir dir(tmp / "shared.runs");
  for (const auto& run : campaign.runs) {
    const StoreRow row = store_row(dir.store(run.id()));
    EXPECT_EQ(row.status, "complete") << run.id();
    EXPECT_EQ(row.sessions, 1) << run.id() << "\n" << a.err() << "\n" << b.err();
  }
  // Both merged at their end, the second one adding what the first could not see yet.
  EXPECT_EQ(table_rows(dir.campaign_db(), "runs").size(), 4u);
  for (const std::string& err : {a.err(), b.err()})
    EXPECT_TRUE(contains(err, "4 of 4 runs complete") || contains(err, "all 4 runs are complete"))
        << err;
}

TEST(RunCommand, ASigtermStopsTheChildrenAtACheckpointAndTheNextRunResumes) {
  TempDir tmp;
  const fs::path file = write_campaign(tmp, "stopped", 40.0, nu_grid("0.7"));
  const Campaign campaign = load_campaign(file);
  const CampaignDir dir(tmp / "stopped.runs");
  const std::string id = campaign.runs.at(0).id();
  Process runner({"run", file.string()}, tmp.path(), own_group());
  ASSERT_TRUE(wait_until([&] { return store_row(dir.store(id)).steps > 0; }, 30)) << runner.err();
  runner.signal_it(SIGTERM);
  const auto stopped = runner.wait();
  EXPECT_EQ(stopped.exit_code, 128 + SIGTERM) << stopped.err;
  EXPECT_TRUE(contains(stopped.err, "stopped by a signal")) << stopped.err;
  const StoreRow row = store_row(dir.store(id));
  EXPECT_EQ(row.status, "interrupted");
  EXPECT_GT(row.steps, 0);
  EXPECT_LT(static_cast<std::uint64_t>(row.steps), campaign.runs[0].steps());
  const auto status = runs_by_id(status_json(dir.root(), tmp.path()));
  EXPECT_EQ(status.at(id)["reason"], "interrupted at step " + std::to_string(row.steps) + " of " +
                                         std::to_string(campaign.runs[0].steps()) +
                                         "; resumes from its checkpoint");
  // --dry-run says so, and runs nothing.
  const test_support::ProcessResult dry =
      spinshear("run " + file.string() + " --dry-run", tmp.path());
  EXPECT_EQ(dry.exit_code, 0) << dry.all();
  EXPECT_TRUE(contains(dry.out, id + "  resume: interrupted at step " + std::to_string(row.steps)))
      << dry.out;
  EXPECT_EQ(store_row(dir.store(id)).steps, row.steps);
}

// The ETA's arithmetic: the running runs' remaining time, then the queued runs, each on the
// worker that frees first.
TEST(LocalBackend, TheEtaCountsTheQueuedRunsOnTheWorkersThatFreeFirst) {
  // Two running with 1 s left and six queued of 3 s on two workers: (2 + 18) / 2 = 10 s, not
  // the 1 s of the running ones alone.
  EXPECT_DOUBLE_EQ(finish_seconds({1.0, 1.0}, std::vector<double>(6, 3.0), 2), 10.0);
  // A last run alone is not shared: 4 s of one run on two workers is 4 s, not 2 s.
  EXPECT_DOUBLE_EQ(finish_seconds({}, {4.0}, 2), 4.0);
  // Uneven: 3 s and 1 s left, then 2 s and 2 s: 1+2 = 3, then 3+2 on the first free = 5.
  EXPECT_DOUBLE_EQ(finish_seconds({3.0, 1.0}, {2.0, 2.0}, 2), 5.0);
  EXPECT_DOUBLE_EQ(finish_seconds({}, {}, 4), 0.0);
  EXPECT_DOUBLE_EQ(finish_seconds({2.0}, {1.0, 1.0, 1.0}, 1), 5.0);
}

// The merge follows the last run: the ETA adds its estimate after the runs' finish, scaled up
// like the runs' on a machine slower than the cost model (never down).
TEST(LocalBackend, TheEtaCountsTheMergeAfterTheLastRun) {
  // 10 s of runs on two workers, then a 68 s merge: 78 s, not the 10 s of the runs alone.
  EXPECT_DOUBLE_EQ(eta_seconds({1.0, 1.0}, std::vector<double>(6, 3.0), 2, 68.0, 1.0), 78.0);
  // Runs twice as slow as their estimates: the merge's estimate doubles too.
  EXPECT_DOUBLE_EQ(eta_seconds({}, {4.0}, 2, 5.0, 2.0), 14.0);
  // Faster than estimated: the merge, which the disk sets, is not made shorter.
  EXPECT_DOUBLE_EQ(eta_seconds({}, {4.0}, 2, 5.0, 0.5), 9.0);
  EXPECT_DOUBLE_EQ(eta_seconds({}, {}, 2, 0.0, 1.0), 0.0);
}

// A run started now gets the free cores shared among the runs that start with it, no more than
// its size can use (N / particles_per_thread), no fewer than one or than its own `threads`.
TEST(LocalBackend, ARunGetsItsShareOfTheFreeCores) {
  auto campaign_with = [](const std::string& scene_extra) {
    return parse(
        "[campaign]\nname = \"share\"\nseed = 1\n\n[scene]\nbox = 200.0\n"
        "dt = 0.01\nwarmup_strain = 0.1\nmeasure_strain = 0.1\n" +
        scene_extra + "\n[[grid]]\nnu = [0.7, 0.05]\nmu = 0.3\ngamma_dot = 1e-2\n");
  };
  const Campaign campaign = campaign_with("");
  ASSERT_EQ(campaign.runs.size(), 2u);
  const bool dense_first = campaign.runs[0].spec.scene.nu > 0.5;
  const PlannedRun& big = campaign.runs[dense_first ? 0 : 1];
  const PlannedRun& small = campaign.runs[dense_first ? 1 : 0];
  ASSERT_EQ(big.spec.scene.particle_count(), 8913u);  // useful threads: 8913 / 2048 = 4
  ASSERT_LT(small.spec.scene.particle_count(), 2048u);
  EXPECT_EQ(run_threads(big, 2, 0, 1), 2u);   // one run alone on two cores: both
  EXPECT_EQ(run_threads(big, 2, 0, 2), 1u);   // two runs starting together: one each
  EXPECT_EQ(run_threads(big, 4, 1, 1), 3u);   // the cores the running runs leave
  EXPECT_EQ(run_threads(big, 2, 2, 1), 1u);   // none free: still one
  EXPECT_EQ(run_threads(big, 16, 0, 1), 4u);  // no more than the size can use
  EXPECT_EQ(run_threads(small, 8, 0, 1), 1u);

  const Campaign own = campaign_with("threads = 3\n");
  EXPECT_EQ(run_threads(own.runs[0], 2, 0, 2), 3u);  // the campaign's own `threads` is the least
}

// One run on a machine of several cores takes them all (the share above), and its store is the
// one of a run on one thread, row for row, bit for bit.
TEST(RunCommand, ALoneRunFillsTheMachineAndStoresWhatOneThreadStores) {
  TempDir tmp;
  const fs::path file = tmp / "alone.toml";
  write_text(file,
             "[campaign]\nname = \"alone\"\nseed = 3\n\n[scene]\nbox = 150.0\ndt = 0.01\n"
             "warmup_strain = 0.02\nmeasure_strain = 0.02\nsample_interval = 20\n"
             "gr_interval = 5\nrecord = { collisions = true, samples = true, gr = true }\n\n"
             "[[grid]]\nnu = 0.7\nmu = 0.5\ngamma_dot = 1e-2\ntau_scaled = 5.0\n");
  const Campaign campaign = load_campaign(file);
  ASSERT_EQ(campaign.runs.size(), 1u);
  const unsigned expected = run_threads(campaign.runs[0], available_cpus(), 0, 1);
  const test_support::ProcessResult shared =
      spinshear("run " + file.string() + " --dir " + (tmp / "shared").string(), tmp.path());
  ASSERT_EQ(shared.exit_code, 0) << shared.all();
  if (expected > 1)
    EXPECT_TRUE(contains(shared.err, "started on " + std::to_string(expected) + " threads"))
        << shared.err;
  else
    EXPECT_FALSE(contains(shared.err, " threads")) << shared.err;
  const test_support::ProcessResult one = spinshear(
      "run " + file.string() + " --dir " + (tmp / "one").string() + " --threads-per-run 1",
      tmp.path());
  ASSERT_EQ(one.exit_code, 0) << one.all();
  EXPECT_FALSE(contains(one.err, " threads")) << one.err;
  const std::string id = campaign.runs[0].id();
  const fs::path a = CampaignDir(tmp / "shared").store(id), b = CampaignDir(tmp / "one").store(id);
  for (const std::string table :
       {"collisions", "samples", "summaries", "run_results", "pair_distribution"}) {
    const auto rows = table_rows(a, table);
    EXPECT_FALSE(rows.empty()) << table;
    EXPECT_EQ(rows, table_rows(b, table)) << table;
  }
}

// A sample's ψ6 and g(r) are computed beside the steps when a run of 2048 disks or more has a
// second CPU (2200 here), in line when spinshear run fills the cores (run-one
// --structure-in-line): the same rows either way.
TEST(RunCommand, RunOneStoresTheSameRowsWithTheSamplesStructureInLine) {
  TempDir tmp;
  const fs::path file = tmp / "structure.toml";
  write_text(file,
             "[campaign]\nname = \"structure\"\nseed = 4\n\n[scene]\nbox = 96.0\ndt = 0.01\n"
             "warmup_strain = 0.05\nmeasure_strain = 0.3\nsample_interval = 20\n"
             "gr_interval = 3\nrecord = { samples = true, gr = true }\n\n"
             "[[grid]]\nnu = 0.75\nmu = 0.3\ngamma_dot = 1e-2\n");
  const Campaign campaign = load_campaign(file);
  ASSERT_EQ(campaign.runs.size(), 1u);
  const std::string id = campaign.runs[0].id();
  for (const char* way : {"beside", "in-line"}) {
    const std::string extra = std::string(way) == "in-line" ? " --structure-in-line" : "";
    const test_support::ProcessResult r = spinshear(
        "run-one " + file.string() + " --dir " + (tmp / way).string() + " --run " + id + extra,
        tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.all();
  }
  const fs::path a = CampaignDir(tmp / "beside").store(id),
                 b = CampaignDir(tmp / "in-line").store(id);
  for (const std::string table :
       {"samples", "summaries", "run_results", "pair_distribution", "contact_distribution"}) {
    const auto rows = table_rows(a, table);
    EXPECT_FALSE(rows.empty()) << table;
    EXPECT_EQ(rows, table_rows(b, table)) << table;
  }
}

// Seconds of a duration as schema::duration_text writes it ("41 s", "2.5 min", "1.1 h").
double seconds_of(const std::string& text) {
  std::istringstream in(text);
  double value = 0;
  std::string unit;
  in >> value >> unit;
  return value * (unit.starts_with("h") ? 3600.0 : unit.starts_with("min") ? 60.0 : 1.0);
}

// Under load, two jobs on two cores (the other engineers' work on the same machine comes on
// top): from the first progress line on (the plan's cost model gives it before any run has made
// progress), the ETA's two parts are checked against what really followed. The runs' part (the
// ETA less its merge) against the time the runs really had left: a factor of 2.5, plus 1 s. Why:
// the first lines stand on the cost model, which measures one run alone, while two at a time
// each run at 55-70 % of that speed on this VM (docs/campaigns.md), so up to 1.8x slower, until
// the runs' own speed takes over after their first second; the 1 s is the ETA's rounding and the
// start and end of the run processes, which no estimate counts. The merge's part against the
// merge's measured time (the run says how long it took): within a factor of 10, plus 1 s. The
// ETA scales the merge by the runs' slowdown, and a loaded machine slows a merge 5-10x
// (docs/campaigns.md), but these four small stores merge in a fraction of a second whatever the
// load, so a busy machine (a build beside the suite) made the merge's part 3.2 s of a last 1.1 s
// and failed a single bound on the sum.
TEST(RunCommand, TheEtaOfTwoJobsOnTwoCoresCountsTheQueuedRunsAndTheMergeFromTheFirstLine) {
  TempDir tmp;
  const fs::path file = write_campaign(tmp, "eta", 60.0, nu_grid("[0.5, 0.6, 0.7, 0.75]"));
  const test_support::ProcessResult r =
      spinshear("run " + file.string() + " --jobs 2 --progress-seconds 0.1", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const auto total_at = r.err.find(" in ", r.err.find("runs complete ("));
  ASSERT_NE(total_at, std::string::npos) << r.err;
  const auto merge_at = r.err.find(" merged now, in ");
  ASSERT_NE(merge_at, std::string::npos) << r.err;
  const double runs = seconds_of(r.err.substr(total_at + 4));
  const double merge = seconds_of(r.err.substr(merge_at + 16));
  std::istringstream lines(r.err);
  std::size_t checked = 0, two_running = 0;
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with("[")) continue;
    const double elapsed = seconds_of(line.substr(1));
    const auto eta_at = line.rfind("; ETA ");
    ASSERT_NE(eta_at, std::string::npos) << line;
    ASSERT_NE(line[eta_at + 6], '?') << "no ETA on a progress line: " << line;
    const double eta = seconds_of(line.substr(eta_at + 6));
    const auto share_at = line.find("(the merge ", eta_at);
    ASSERT_NE(share_at, std::string::npos) << "the ETA counts the merge: " << line;
    const double merge_share = seconds_of(line.substr(share_at + 11));
    EXPECT_GT(merge_share, 0.0) << line;
    EXPECT_LT(merge_share, 10.0 * merge + 1.0) << line << "\n(the merge took " << merge << " s)";
    EXPECT_GT(merge_share, merge / 10.0 - 1.0) << line << "\n(the merge took " << merge << " s)";
    const double runs_left = std::max(runs - elapsed, 0.0), runs_eta = eta - merge_share;
    EXPECT_LT(runs_eta, 2.5 * runs_left + 1.0) << line << "\n(" << runs_left << " s were left)";
    EXPECT_GT(runs_eta, runs_left / 2.5 - 1.0) << line << "\n(" << runs_left << " s were left)";
    two_running += line.find(", 2 running") != std::string::npos;
    ++checked;
  }
  EXPECT_GE(checked, 3u) << r.err;
  EXPECT_GE(two_running, 2u) << "two jobs at once: " << r.err;
}

// A long merge says how far it has come: one call per run store, with bytes for the rate and
// the ETA, and a line on stderr every few seconds (the campaign's final merge of 16 GB took
// 13 minutes without a word before).
}  // namespace
}  // namespace spinshear::runner
