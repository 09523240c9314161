// Two merges of the same campaign give the same database (issue 24, item 9): the run keys and
// the collision ids of campaign.sqlite are a function of the runs it holds (runs in the order of
// their ids, collisions in the engine's order within each run), not of when each run was
// merged. A later rework of the merge for speed must keep this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/schema/store.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

namespace fs = std::filesystem;
using namespace test_support;

// Every row of every table, each table in the order of all its columns: equal texts mean equal
// databases (the file's pages may be laid out differently).
std::string content_of(const fs::path& database) {
  schema::Store store(database, {.read_only = true, .create = false});
  std::vector<std::string> tables;
  {
    schema::Statement names = store.prepare(
        "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
        "ORDER BY name");
    while (names.step()) tables.push_back(names.column_text(0));
  }
  std::string text;
  for (const auto& table : tables) {
    schema::Statement columns = store.prepare("SELECT count(*) FROM pragma_table_info(?)");
    columns.bind(1, std::string_view(table));
    columns.step();
    const int n = static_cast<int>(columns.column_int(0));
    std::string order;
    for (int k = 1; k <= n; ++k) order += (k > 1 ? ", " : "") + std::to_string(k);
    schema::Statement rows = store.prepare("SELECT * FROM \"" + table + "\" ORDER BY " + order);
    text += "== " + table + "\n";
    while (rows.step()) {
      for (int k = 0; k < rows.columns(); ++k)
        text += (rows.is_null(k) ? std::string("NULL") : rows.column_text(k)) + "|";
      text += "\n";
    }
  }
  return text;
}

TEST(MergeDeterminism, TwoMergesOfTheSameCampaignGiveTheSameDatabase) {
  TempDir tmp;
  const fs::path file = tmp / "order.toml";
  write_text(file, campaign_text("order", 1.0,
                                 "[[grid]]\nnu = [0.5, 0.6, 0.7]\nmu = 0.3\ngamma_dot = 1e-2\n"));
  // A: the whole campaign run and merged at once.
  const ProcessResult run = spinshear("run " + file.string() + " --quiet --jobs 2", tmp.path());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const fs::path folder = tmp / "order.runs";
  const std::string once = content_of(folder / "campaign.sqlite");

  // B: the same stores merged in two steps, the run with the largest id first, so that the runs
  // merged later sort before it.
  const CampaignDir dir(folder);
  std::vector<std::string> ids = dir.run_ids();
  ASSERT_EQ(ids.size(), 3u);
  fs::create_directories(tmp / "aside");
  for (std::size_t k = 0; k + 1 < ids.size(); ++k)
    fs::rename(dir.run_dir(ids[k]), tmp / "aside" / ids[k]);
  const fs::path stepwise = tmp / "stepwise.sqlite";
  const ProcessResult first =
      spinshear("merge " + folder.string() + " --out " + stepwise.string(), tmp.path());
  ASSERT_EQ(first.exit_code, 0) << first.all();
  for (std::size_t k = 0; k + 1 < ids.size(); ++k)
    fs::rename(tmp / "aside" / ids[k], dir.run_dir(ids[k]));
  const ProcessResult second =
      spinshear("merge " + folder.string() + " --out " + stepwise.string(), tmp.path());
  ASSERT_EQ(second.exit_code, 0) << second.all();
  EXPECT_TRUE(contains(second.out, "merged 2 runs")) << second.out;

  // C: one merge into a new file, again.
  const fs::path again = tmp / "again.sqlite";
  ASSERT_EQ(
      spinshear("merge " + folder.string() + " --out " + again.string(), tmp.path()).exit_code, 0);

  EXPECT_EQ(content_of(stepwise), once);
  EXPECT_EQ(content_of(again), once);
  // The keys themselves: runs 1..n by id, collisions 1..M by run.
  schema::Store store(stepwise, {.read_only = true, .create = false});
  schema::Statement keys = store.prepare("SELECT run, run_id FROM runs ORDER BY run");
  std::vector<std::string> by_key;
  std::int64_t expected = 1;
  while (keys.step()) {
    EXPECT_EQ(keys.column_int(0), expected++);
    by_key.push_back(keys.column_text(1));
  }
  EXPECT_TRUE(std::is_sorted(by_key.begin(), by_key.end()));
  EXPECT_GT(store.count("SELECT 1 FROM collisions"), 0);
  EXPECT_EQ(store.count("SELECT 1 FROM (SELECT collision_id, row_number() OVER (ORDER BY run, "
                        "collision_id) AS k FROM collisions) WHERE collision_id <> k"),
            0);
}

}  // namespace
}  // namespace spinshear::runner
