// merge_store: run files into one campaign database, each run once, rows unchanged.
#include "spinshear/schema/merge.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <map>
#include <thread>

#include "spinshear/runner/execute_run.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::dump;
using test_support::ProcessResult;
using test_support::scalar;
using test_support::TempDir;

TEST(Merge, CopiesCompleteRunsOnceWithTheirRows) {
  TempDir dir;
  RunSpec a = test_support::small_spec(0.4), b = a, c = a;
  b.scene.mu = 0.6;
  c.scene.seed = 99;
  execute_run(a, dir / "a.sqlite");
  execute_run(b, dir / "b.sqlite");
  ExecuteOptions stop_early;
  stop_early.stop_requested = [] { return true; };
  execute_run(c, dir / "c.sqlite", stop_early);  // interrupted: not complete

  const auto campaign_file = dir / "campaign.sqlite";
  Store campaign(campaign_file);
  MergeReport first = merge_store(campaign, dir / "a.sqlite");
  EXPECT_EQ(first.merged, 1u);
  MergeReport second = merge_store(campaign, dir / "b.sqlite");
  EXPECT_EQ(second.merged, 1u);
  MergeReport again = merge_store(campaign, dir / "a.sqlite");
  EXPECT_EQ(again.merged, 0u);
  EXPECT_EQ(again.already_present, 1u);
  MergeReport unfinished = merge_store(campaign, dir / "c.sqlite");
  EXPECT_EQ(unfinished.not_complete, 1u);

  EXPECT_EQ(scalar(campaign_file, "SELECT count(*), count(DISTINCT run_id) FROM runs"), "2|2");
  const std::string b_key =
      scalar(campaign_file, "SELECT run FROM runs WHERE run_id = '" + b.id() + "'");
  EXPECT_EQ(b_key, "2");
  // The rows of run b, without the keys merging renumbers, are those of b's own file.
  const std::string collisions =
      "SELECT i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t, "
      "post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, "
      "complete, theta FROM collisions WHERE run = ";
  EXPECT_EQ(dump(campaign_file, collisions + b_key + " ORDER BY collision_id"),
            dump(dir / "b.sqlite", collisions + "1 ORDER BY collision_id"));
  for (const char* table :
       {"summaries", "samples", "pair_distribution", "profiles", "run_results"}) {
    const std::string sql = std::string("SELECT * FROM ") + table + " WHERE run = ";
    auto strip = [](std::vector<std::string> rows) {
      for (auto& row : rows) row = row.substr(row.find('|'));
      return rows;
    };
    EXPECT_EQ(strip(dump(campaign_file, sql + b_key)), strip(dump(dir / "b.sqlite", sql + "1")))
        << table;
  }
  EXPECT_EQ(scalar(campaign_file, "SELECT count(*) FROM checkpoints"), "0");
}

// renumber_runs over the two collision tables: runs merged against their ids' order, one of
// them with double rows, get the keys 1..n by run_id, and the collisions the ids 1..M by (run,
// engine order) across both tables; every row stays in its table with its values, the
// collision ranges follow their rows, and a second call finds nothing to do.
TEST(Merge, RenumberingKeysRunsAndCollisionsOfBothTablesInOrder) {
  TempDir dir;
  std::vector<RunSpec> specs(3, test_support::small_spec(0.4));
  specs[1].scene.mu = 0.6;
  specs[2].scene.seed = 99;
  specs[2].record.collisions_in_double = true;
  std::vector<std::pair<std::string, std::filesystem::path>> runs;  // run_id, file
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const auto file = dir / ("run-" + std::to_string(k) + ".sqlite");
    execute_run(specs[k], file);
    runs.emplace_back(specs[k].id(), file);
  }
  // Merged in the order b, c, a of their ids: every run key and every collision id is out of
  // order.
  std::sort(runs.begin(), runs.end());
  std::rotate(runs.begin(), runs.begin() + 1, runs.end());

  const auto campaign_file = dir / "campaign.sqlite";
  Store campaign(campaign_file);
  for (const auto& [id, file] : runs) merge_store(campaign, file);
  ASSERT_GT(std::stoi(scalar(campaign_file, "SELECT count(*) FROM collision_rows")), 0);
  ASSERT_GT(std::stoi(scalar(campaign_file, "SELECT count(*) FROM collision_rows_double")), 0);

  // Each table's rows by run_id, in the engine's order within a run, without the keys.
  auto rows_by_id = [&](const std::string& table) {
    std::string columns;
    for (const std::string& c : dump(campaign_file, "SELECT name FROM pragma_table_info('" + table +
                                                        "') WHERE name NOT "
                                                        "IN ('run', 'collision_id') ORDER BY cid"))
      columns += ", t.\"" + c + "\"";
    // The collisions in their order within each run; other rows sorted.
    const bool ordered = table.starts_with("collision_rows");
    std::vector<std::string> rows =
        dump(campaign_file, "SELECT r.run_id" + columns + " FROM " + table +
                                " AS t JOIN runs AS r ON r.run = t.run ORDER BY r.run_id" +
                                (ordered ? ", t.collision_id" : ""));
    if (!ordered) std::sort(rows.begin(), rows.end());
    return rows;
  };
  const std::vector<std::string> tables =
      dump(campaign_file,
           "SELECT m.name FROM sqlite_schema AS m, pragma_table_info(m.name) AS c WHERE m.type = "
           "'table' AND m.name NOT IN ('runs', 'collision_ranges') AND c.name = 'run' ORDER BY "
           "m.name");
  std::map<std::string, std::vector<std::string>> before;
  for (const std::string& table : tables) before[table] = rows_by_id(table);
  // collision_rows has no run column: its rows by run_id through their key's run.
  const std::string packed_rows =
      "SELECT r.run_id, t.row_key & 4294967295, t.pair, t.first_step, t.steps, t.pre_xi, "
      "t.post_xi, t.angles, t.friction_overlap, t.spring_normal FROM collision_rows AS t JOIN runs "
      "AS r ON (t.row_key >> 32) + 1 = r.run ORDER BY r.run_id, t.row_key";
  const std::vector<std::string> packed_before = dump(campaign_file, packed_rows);
  ASSERT_FALSE(packed_before.empty());
  const auto runs_before = dump(campaign_file, "SELECT * FROM runs ORDER BY run_id");
  const std::string double_id = specs[2].id();
  const std::string double_key_before =
      scalar(campaign_file, "SELECT run FROM runs WHERE run_id = '" + double_id + "'");

  ASSERT_TRUE(renumber_runs(campaign));

  EXPECT_EQ(dump(campaign_file, "SELECT run FROM runs ORDER BY run_id"),
            (std::vector<std::string>{"1", "2", "3"}));
  const std::string double_key =
      scalar(campaign_file, "SELECT run FROM runs WHERE run_id = '" + double_id + "'");
  EXPECT_NE(double_key, double_key_before) << "the double run must have been renumbered";
  // Collision ids 1..M over both tables, in run order, each run's rows one block.
  EXPECT_EQ(scalar(campaign_file,
                   "SELECT count(*) FROM (SELECT collision_id, row_number() OVER (ORDER BY run, "
                   "collision_id) AS k FROM (SELECT (row_key >> 32) + 1 AS run, row_key & "
                   "4294967295 AS collision_id FROM collision_rows UNION ALL SELECT run, "
                   "collision_id FROM collision_rows_double)) WHERE collision_id <> k"),
            "0");
  EXPECT_EQ(scalar(campaign_file,
                   "SELECT count(*) FROM collision_rows_double WHERE run <> " + double_key),
            "0");
  EXPECT_EQ(scalar(campaign_file,
                   "SELECT count(*) FROM collision_rows WHERE (row_key >> 32) + 1 = " + double_key),
            "0");
  for (const std::string& table : tables) EXPECT_EQ(rows_by_id(table), before[table]) << table;
  // Renumbered, the packed rows are the same rows of the same runs, each run's ids from 1 + the
  // collisions before it (so the ids, second column, change and the values do not).
  auto values_of = [](std::vector<std::string> rows) {
    for (std::string& row : rows) {
      const auto first = row.find('|'), second = row.find('|', first + 1);
      row.erase(first, second - first);
    }
    return rows;
  };
  EXPECT_EQ(values_of(dump(campaign_file, packed_rows)), values_of(packed_before));
  // The runs' rows are their rows before, the key aside.
  auto without_key = [](std::vector<std::string> rows) {
    for (auto& row : rows) row = row.substr(row.find('|'));
    return rows;
  };
  EXPECT_EQ(without_key(dump(campaign_file, "SELECT * FROM runs ORDER BY run_id")),
            without_key(runs_before));
  // Each run's range names its rows.
  EXPECT_EQ(dump(campaign_file, "SELECT * FROM collision_ranges ORDER BY run"),
            dump(campaign_file,
                 "SELECT run, count(*), min(collision_id), max(collision_id), min(first_step), "
                 "max(first_step) FROM collisions GROUP BY run ORDER BY run"));
  EXPECT_EQ(scalar(campaign_file, "SELECT count(*) FROM collision_ranges"), "3");
  EXPECT_EQ(scalar(campaign_file, "PRAGMA integrity_check"), "ok");
  EXPECT_FALSE(renumber_runs(campaign)) << "the keys are in order: nothing to renumber";
}

// A campaign database of the layout before versions 12 and 13 (two runs, so that the second's
// keys carry their run) migrates to the same raw rows and the same views, to the bit.
TEST(Merge, ACampaignDatabaseOfTheOlderLayoutMigratesToTheSameRowsAndViews) {
  TempDir dir;
  RunSpec a = test_support::small_spec(0.4), b = a;
  b.scene.mu = 0.6;
  execute_run(a, dir / "a.sqlite");
  execute_run(b, dir / "b.sqlite");
  const auto campaign_file = dir / "campaign.sqlite";
  {
    Store campaign(campaign_file);
    ASSERT_EQ(merge_store(campaign, dir / "a.sqlite").merged, 1u);
    ASSERT_EQ(merge_store(campaign, dir / "b.sqlite").merged, 1u);
  }
  const std::vector<std::string> queries = {
      "SELECT * FROM collisions ORDER BY run, collision_id",
      "SELECT * FROM collisions_derived ORDER BY run, collision_id",
      "SELECT * FROM samples ORDER BY run, step", "SELECT * FROM collision_rows",
      "SELECT * FROM sample_rows"};
  std::vector<std::vector<std::string>> today;
  for (const std::string& q : queries) today.push_back(dump(campaign_file, q));
  ASSERT_GT(std::stoi(scalar(campaign_file, "SELECT count(*) FROM collisions WHERE run = 2")), 0);
  {
    Store campaign(campaign_file);
    test_support::write_version_11_layout(campaign);
    campaign.execute("PRAGMA user_version = 11");
  }
  EXPECT_EQ(scalar(campaign_file, "SELECT type FROM sqlite_schema WHERE name = 'samples'"),
            "table");
  { Store campaign(campaign_file); }  // migrated to versions 12 and 13
  EXPECT_EQ(scalar(campaign_file, "PRAGMA user_version"), std::to_string(current_schema_version()));
  for (std::size_t k = 0; k < queries.size(); ++k)
    EXPECT_TRUE(dump(campaign_file, queries[k]) == today[k]) << queries[k];
}

TEST(Merge, ACollisionStoredTwiceFailsTheMergeAndChangesNothing) {
  // The campaign's unique index of the double-precision rows proves that no collision was stored
  // twice (two processes writing the same run into one file would do that); the compact rows,
  // keyed by (run - 1) << 32 | collision_id, have no such index (docs/schema.md, Indexes).
  TempDir dir;
  const auto file = dir / "run.sqlite";
  RunSpec spec = test_support::small_spec(0.6);
  spec.record.collisions_in_double = true;
  ASSERT_EQ(test_support::execute_until_poll(spec, file, 400).outcome, RunOutcome::interrupted);
  test_support::raw_execute(
      file,
      "INSERT INTO collision_rows_double (run, i, j, first_step, last_step, pre_kx, pre_ky, "
      "pre_xi_n, pre_xi_t, max_overlap, interference, complete) "
      "SELECT run, i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t, "
      "max_overlap, interference, complete FROM collision_rows_double WHERE collision_id = 1;"
      "UPDATE checkpoints SET last_collision_id = last_collision_id + 1");
  ASSERT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);

  const auto campaign_file = dir / "campaign.sqlite";
  RunSpec other = spec;
  other.scene.seed = 3;
  execute_run(other, dir / "other.sqlite");
  Store campaign(campaign_file);
  merge_store(campaign, dir / "other.sqlite");
  const auto before = test_support::results_of(campaign_file);
  try {
    merge_store(campaign, file);
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("already stored"), std::string::npos) << message;
  }
  EXPECT_EQ(test_support::results_of(campaign_file), before);
}

TEST(Merge, RefusesAFileThatIsNotAStore) {
  TempDir dir;
  Store campaign(dir / "campaign.sqlite");
  test_support::write_text(dir / "junk.sqlite", "junk");
  try {
    merge_store(campaign, dir / "junk.sqlite");
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "junk.sqlite").string()), std::string::npos);
  }
  EXPECT_THROW(merge_store(campaign, dir / "campaign.sqlite"), StoreError);
  EXPECT_EQ(scalar(dir / "campaign.sqlite", "SELECT count(*) FROM runs"), "0");
}

TEST(Merge, RefusesARunStoreOrAStoreWithAnUnfinishedRunAsItsTarget) {
  TempDir dir;
  RunSpec complete = test_support::small_spec(0.3), unfinished = complete, other = complete;
  unfinished.scene.mu = 0.6;
  other.scene.seed = 99;
  execute_run(complete, dir / "complete.sqlite");
  execute_run(other, dir / "other.sqlite");
  ExecuteOptions stop_early;
  stop_early.stop_requested = [] { return true; };
  execute_run(unfinished, dir / "unfinished.sqlite", stop_early);
  const auto complete_rows = test_support::results_of(dir / "complete.sqlite");
  const auto unfinished_rows = test_support::results_of(dir / "unfinished.sqlite");
  for (const auto& [target, reason] :
       {std::pair{dir / "unfinished.sqlite", "holds a run that is not complete"},
        std::pair{dir / "complete.sqlite", "is a run's own store"}}) {
    SCOPED_TRACE(target.string());
    try {
      Store campaign(target);
      merge_store(campaign, dir / "other.sqlite");
      ADD_FAILURE() << "expected a StoreError";
    } catch (const StoreError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(target.string() + ": " + reason), std::string::npos) << message;
    }
  }
  EXPECT_EQ(test_support::results_of(dir / "complete.sqlite"), complete_rows);
  EXPECT_EQ(test_support::results_of(dir / "unfinished.sqlite"), unfinished_rows);
  // The unfinished run still resumes and completes in its own store.
  EXPECT_EQ(execute_run(unfinished, dir / "unfinished.sqlite").outcome, RunOutcome::completed);
  // A campaign database (it has the indexes) takes runs again and again.
  Store campaign(dir / "campaign.sqlite");
  EXPECT_EQ(merge_store(campaign, dir / "complete.sqlite").merged, 1u);
  EXPECT_EQ(merge_store(campaign, dir / "other.sqlite").merged, 1u);
}

TEST(MergeCommand, AfterASigkillOfACampaignTheInterruptedRunsStoreIsNoTarget) {
  // The scenario: merge --out DIR/runs/<an interrupted run>/run.sqlite was accepted,
  // and from then on that run failed on every attempt ("holds 3 runs").
  TempDir dir;
  const auto file = dir / "c.toml";
  test_support::write_text(file,
                           "[campaign]\nname = \"c\"\nseed = 5\n\n[scene]\nbox = 18.0\n"
                           "warmup_strain = 0.5\nmeasure_strain = 30\nsample_interval = 20\n"
                           "record = { collisions = true, samples = true, gr = true }\n"
                           "checkpoint_seconds = 0.05\n\n[[grid]]\nnu = [0.5, 0.6]\nmu = 0.3\n"
                           "gamma_dot = 1e-2\n");
  const auto runs = dir / "c.runs" / "runs";
  ASSERT_EQ(
      test_support::run_spinshear({"run-one", file.string(), "--index", "0"}, dir.path()).exit_code,
      0);
  std::filesystem::path interrupted;
  {
    test_support::Process one({"run-one", file.string(), "--index", "1"}, dir.path());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (interrupted.empty() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(runs, ec)) {
        const auto store = entry.path() / "run.sqlite";
        if (!std::filesystem::exists(store)) continue;
        try {
          if (scalar(store,
                     "SELECT count(*) FROM checkpoints JOIN runs USING (run) WHERE "
                     "status <> 'complete'") == "1")
            interrupted = store;
        } catch (const std::runtime_error&) {
          // not readable yet
        }
      }
    }
    one.signal_it(SIGKILL);
    one.wait();
  }
  ASSERT_FALSE(interrupted.empty()) << "run 1 never saved a checkpoint";
  const auto rows = test_support::results_of(interrupted);
  const ProcessResult into_run = test_support::run_spinshear(
      {"merge", (dir / "c.runs").string(), "--out", interrupted.string()}, dir.path());
  EXPECT_NE(into_run.exit_code, 0) << into_run.err;
  EXPECT_NE(into_run.err.find("inside the campaign's"), std::string::npos) << into_run.err;
  EXPECT_EQ(test_support::results_of(interrupted), rows);
  // A copy elsewhere is refused too: it holds an unfinished run.
  const auto copy = dir / "copy.sqlite";
  std::filesystem::copy_file(interrupted, copy);
  if (std::filesystem::exists(interrupted.string() + "-wal"))  // the killed run's last commits
    std::filesystem::copy_file(interrupted.string() + "-wal", copy.string() + "-wal");
  const ProcessResult into_copy = test_support::run_spinshear(
      {"merge", (dir / "c.runs").string(), "--out", copy.string()}, dir.path());
  EXPECT_NE(into_copy.exit_code, 0) << into_copy.err;
  EXPECT_NE(into_copy.err.find("holds a run that is not complete"), std::string::npos)
      << into_copy.err;
  // The interrupted run resumes and completes; the merge then takes both runs.
  const ProcessResult resumed =
      test_support::run_spinshear({"run-one", file.string(), "--index", "1"}, dir.path());
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(scalar(interrupted, "SELECT status FROM runs"), "complete");
  // A store another process has open for writing is left out as running, not an error.
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t writer = fork();
  if (writer == 0) {
    close(ready[0]);
    try {
      Store store(interrupted);
      [[maybe_unused]] const auto n = write(ready[1], "y", 1);
      pause();
    } catch (...) {
    }
    _exit(3);
  }
  close(ready[1]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  close(ready[0]);
  const ProcessResult busy =
      test_support::run_spinshear({"merge", (dir / "c.runs").string()}, dir.path());
  kill(writer, SIGKILL);
  waitpid(writer, nullptr, 0);
  EXPECT_EQ(busy.exit_code, 0) << busy.err;
  EXPECT_NE(busy.out.find("merged 1 run"), std::string::npos) << busy.out;
  EXPECT_NE(busy.out.find("1 running, left out"), std::string::npos) << busy.out;
  const ProcessResult merged =
      test_support::run_spinshear({"merge", (dir / "c.runs").string()}, dir.path());
  EXPECT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_NE(merged.out.find("merged 1 run"), std::string::npos) << merged.out;
  EXPECT_NE(merged.out.find("it holds 2 complete runs"), std::string::npos) << merged.out;
}

}  // namespace
}  // namespace spinshear::schema
