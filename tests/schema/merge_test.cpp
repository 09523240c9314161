// merge_store: run files into one campaign database, each run once, rows unchanged.
#include <gtest/gtest.h>

#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/merge.hpp"
#include "test_support.hpp"

namespace spinshear::schema {
namespace {

using testing::dump;
using testing::scalar;
using testing::TempDir;

TEST(Merge, CopiesCompleteRunsOnceWithTheirRows) {
  TempDir dir;
  RunSpec a = testing::small_spec(0.4), b = a, c = a;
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
  const std::string b_key = scalar(campaign_file, "SELECT run FROM runs WHERE run_id = '" + b.id() + "'");
  EXPECT_EQ(b_key, "2");
  // The rows of run b, without the keys merging renumbers, are those of b's own file.
  const std::string collisions = "SELECT i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t, "
                                 "post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, "
                                 "complete, theta FROM collisions WHERE run = ";
  EXPECT_EQ(dump(campaign_file, collisions + b_key + " ORDER BY collision_id"),
            dump(dir / "b.sqlite", collisions + "1 ORDER BY collision_id"));
  for (const char* table : {"summaries", "samples", "pair_distribution", "profiles", "run_results"}) {
    const std::string sql = std::string("SELECT * FROM ") + table + " WHERE run = ";
    auto strip = [](std::vector<std::string> rows) {
      for (auto& row : rows) row = row.substr(row.find('|'));
      return rows;
    };
    EXPECT_EQ(strip(dump(campaign_file, sql + b_key)), strip(dump(dir / "b.sqlite", sql + "1"))) << table;
  }
  EXPECT_EQ(scalar(campaign_file, "SELECT count(*) FROM checkpoints"), "0");
}

TEST(Merge, ACollisionStoredTwiceFailsTheMergeAndChangesNothing) {
  // The campaign's unique index proves that no collision was stored twice (two processes
  // writing the same run into one file would do that).
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = testing::small_spec(0.6);
  ExecuteOptions options;
  int polls = 0;
  options.stop_requested = [&polls] { return ++polls == 400; };
  ASSERT_EQ(execute_run(spec, file, options).outcome, RunOutcome::interrupted);
  testing::raw_execute(file,
                       "INSERT INTO collisions (run, i, j, first_step, last_step, pre_kx, pre_ky, "
                       "pre_xi_n, pre_xi_t, max_overlap, interference, complete) "
                       "SELECT run, i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t, "
                       "max_overlap, interference, complete FROM collisions WHERE collision_id = 1;"
                       "UPDATE checkpoints SET last_collision_id = last_collision_id + 1");
  ASSERT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);

  const auto campaign_file = dir / "campaign.sqlite";
  RunSpec other = spec;
  other.scene.seed = 3;
  execute_run(other, dir / "other.sqlite");
  Store campaign(campaign_file);
  merge_store(campaign, dir / "other.sqlite");
  const auto before = testing::results_of(campaign_file);
  try {
    merge_store(campaign, file);
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("already stored"), std::string::npos) << message;
  }
  EXPECT_EQ(testing::results_of(campaign_file), before);
}

TEST(Merge, RefusesAFileThatIsNotAStore) {
  TempDir dir;
  Store campaign(dir / "campaign.sqlite");
  testing::write_text(dir / "junk.sqlite", "junk");
  try {
    merge_store(campaign, dir / "junk.sqlite");
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "junk.sqlite").string()), std::string::npos);
  }
  EXPECT_THROW(merge_store(campaign, dir / "campaign.sqlite"), StoreError);
  EXPECT_EQ(scalar(dir / "campaign.sqlite", "SELECT count(*) FROM runs"), "0");
}

}  // namespace
}  // namespace spinshear::schema
