// The collision sums a run stores when it completes (schema/collision_sums.hpp) against the same
// sums from its rows: equal bits for real executed runs, and `tables`, `fit` and `report cost`
// write the same bytes from either, from a campaign database, from a store without the sums and
// from a store of schema version 10.
#include "spinshear/schema/collision_sums.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace sa = spinshear::analysis;
namespace schema = spinshear::schema;
namespace test_support = spinshear::test_support;
namespace fs = std::filesystem;
using test_support::read_text;
using test_support::run_spinshear;
using test_support::TempDir;

namespace {

std::uint64_t bits(double value) {
  return std::bit_cast<std::uint64_t>(value);
}

// Every field, doubles by their bits.
void expect_same_bits(const schema::RunCollisions& a, const schema::RunCollisions& b) {
  EXPECT_EQ(a.total, b.total);
  EXPECT_EQ(a.undefined_angle, b.undefined_angle);
  EXPECT_EQ(a.incomplete, b.incomplete);
  EXPECT_EQ(a.interference, b.interference);
  EXPECT_EQ(a.roughness_histogram, b.roughness_histogram);
  ASSERT_EQ(a.angle_bins.size(), b.angle_bins.size());
  for (std::size_t k = 0; k < a.angle_bins.size(); ++k) {
    SCOPED_TRACE("bin " + std::to_string(k));
    EXPECT_EQ(a.angle_bins[k].angle_count, b.angle_bins[k].angle_count);
    EXPECT_EQ(a.angle_bins[k].roughness_count, b.angle_bins[k].roughness_count);
    EXPECT_EQ(bits(a.angle_bins[k].roughness_mean), bits(b.angle_bins[k].roughness_mean));
    EXPECT_EQ(bits(a.angle_bins[k].roughness_m2), bits(b.angle_bins[k].roughness_m2));
  }
  ASSERT_EQ(a.blocks.size(), b.blocks.size());
  for (std::size_t k = 0; k < a.blocks.size(); ++k) {
    SCOPED_TRACE("block " + std::to_string(k));
    EXPECT_EQ(a.blocks[k].interference, b.blocks[k].interference);
    ASSERT_EQ(a.blocks[k].bins.size(), b.blocks[k].bins.size());
    for (std::size_t j = 0; j < a.blocks[k].bins.size(); ++j) {
      const schema::BlockBinSums &x = a.blocks[k].bins[j], &y = b.blocks[k].bins[j];
      EXPECT_EQ(x.angle_count, y.angle_count);
      EXPECT_EQ(x.roughness_count, y.roughness_count);
      EXPECT_EQ(bits(x.roughness_sum), bits(y.roughness_sum));
      EXPECT_EQ(bits(x.slip_product), bits(y.slip_product));
      EXPECT_EQ(bits(x.slip_squared), bits(y.slip_squared));
    }
  }
}

std::int64_t only_run(schema::Store& store) {
  return store.count("SELECT run FROM runs");
}

// Removes a store's sums, as a store written before they existed has none.
void remove_sums(const fs::path& file) {
  schema::Store store(file);
  for (const char* table : schema::kCollisionSumTables)
    store.execute(std::string("DELETE FROM ") + table);
}

// Makes `file` a store of schema version 10: without the tables of 0011.
void make_version_10(const fs::path& file) {
  schema::Store store(file);
  test_support::write_version_11_layout(store);
  for (const char* table : schema::kCollisionSumTables)
    store.execute(std::string("DROP TABLE ") + table);
  store.execute("PRAGMA user_version = 10");
}

class CollisionSums : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    // Two shear rates and a torque at ν = 0.7, one dense run, and the first at twice the time
    // step, so that `report cost` has a knob to report.
    std::vector<schema::RunSpec> specs = {test_support::tiny_spec(0.7, 0.3, 1e-2, 0.0),
                                          test_support::tiny_spec(0.7, 0.3, 1e-2, 6.0),
                                          test_support::tiny_spec(0.7, 0.3, 5e-3, 0.0),
                                          test_support::tiny_spec(0.8, 0.3, 5e-3, 20.0, 1.0)};
    schema::RunSpec coarse = specs.front();
    coarse.scene.dt *= 2;
    coarse.protocol.warmup_steps /= 2;
    coarse.protocol.measure_steps /= 2;
    specs.push_back(coarse);
    fs::create_directories(dir_->path() / "stored" / "runs");
    runs_ = new std::vector<fs::path>(test_support::build_campaign(
        specs, dir_->path() / "stored" / "runs", dir_->path() / "stored" / "campaign.sqlite"));
  }
  static void TearDownTestSuite() {
    delete runs_;
    delete dir_;
  }
  // A copy of the stored folder named `name`, its run stores changed by `change`.
  static fs::path copy(const std::string& name, void (*change)(const fs::path&)) {
    const fs::path folder = dir_->path() / name;
    fs::create_directories(folder / "runs");
    for (const fs::path& run : *runs_) {
      fs::copy_file(run, folder / "runs" / run.filename());
      if (change) change(folder / "runs" / run.filename());
    }
    return folder;
  }
  static TempDir* dir_;
  static std::vector<fs::path>* runs_;
};
TempDir* CollisionSums::dir_ = nullptr;
std::vector<fs::path>* CollisionSums::runs_ = nullptr;

// A run stores its sums when it completes, and they are the sums of its rows, bit for bit.
TEST_F(CollisionSums, StoredAtCompletionEqualTheRowsBitForBit) {
  for (const fs::path& file : *runs_) {
    SCOPED_TRACE(file.string());
    schema::Store store(file, {.read_only = true, .create = false});
    const std::int64_t run = only_run(store);
    const auto stored = schema::stored_collision_sums(store, run, schema::kStoredThetaBins,
                                                      schema::kStoredTimeBlocks);
    ASSERT_TRUE(stored.has_value());
    const schema::RunCollisions rows =
        schema::sum_collision_rows(store, run, schema::kStoredThetaBins, schema::kStoredTimeBlocks);
    EXPECT_GT(rows.total, 1000u);
    EXPECT_GT(rows.angle_bins[10].roughness_count, 0u);
    expect_same_bits(*stored, rows);
    // The analysis's reader gives the same, and for another binning sums the rows.
    expect_same_bits(sa::read_run_collisions(store, run, 30, 16), rows);
    EXPECT_FALSE(schema::stored_collision_sums(store, run, 7, 16).has_value());
    EXPECT_FALSE(schema::stored_collision_sums(store, run, 30, 5).has_value());
    expect_same_bits(sa::read_run_collisions(store, run, 7, 5),
                     schema::sum_collision_rows(store, run, 7, 5));
  }
}

// A fresh run's writer sums its rows as it binds them, and its completion stores those sums
// without reading the table back (RunWriter, RunningCollisionAggregates): every aggregate it
// stores is what the pass over the table writes, to the bit.
TEST_F(CollisionSums, TheCompletionSumsTheRowsItWroteAsTheTableHoldsThem) {
  const std::vector<std::string> tables = {"collision_ranges",
                                           "roughness_by_angle",
                                           "roughness_by_run",
                                           "collision_sums",
                                           "collision_angle_sums",
                                           "collision_block_sums",
                                           "collision_block_interference",
                                           "collision_roughness_cells"};
  for (const fs::path& stored : *runs_) {
    SCOPED_TRACE(stored.string());
    const fs::path file = dir_->path() / ("read-back-" + stored.filename().string());
    fs::copy_file(stored, file);
    {
      schema::Store store(file);
      schema::write_collision_aggregates(store, only_run(store));
    }
    for (const std::string& table : tables) {
      SCOPED_TRACE(table);
      const std::vector<std::string> at_completion = test_support::table_rows(stored, table);
      EXPECT_FALSE(at_completion.empty());
      EXPECT_EQ(at_completion, test_support::table_rows(file, table));
    }
  }
}

// Given a span of first_step that is not the rows' (a writer that lost count), the completion
// still stores the sums of the rows: it sums them again over their own span.
TEST_F(CollisionSums, AWrongSpanStillStoresTheSumsOfTheRows) {
  const fs::path file = dir_->path() / "wrong-span.sqlite";
  fs::copy_file(runs_->front(), file);
  schema::Store store(file);
  const std::int64_t run = only_run(store);
  const schema::RunCollisions rows =
      schema::sum_collision_rows(store, run, schema::kStoredThetaBins, schema::kStoredTimeBlocks);
  schema::CollisionRange wrong = schema::collision_range(store, run);
  wrong.first_step_max -= 1000;  // the last blocks would be cut differently
  EXPECT_EQ(schema::write_collision_aggregates(store, run, wrong).collisions, rows.total);
  expect_same_bits(*schema::stored_collision_sums(store, run, 30, 16), rows);
  // And without a span, it reads the rows' first.
  schema::write_collision_aggregates(store, run);
  expect_same_bits(*schema::stored_collision_sums(store, run, 30, 16), rows);
}

// The merge copies them; the campaign database gives what the run stores give.
TEST_F(CollisionSums, MergeCopiesThem) {
  const fs::path campaign = dir_->path() / "stored" / "campaign.sqlite";
  EXPECT_EQ(test_support::scalar(campaign, "SELECT count(*) FROM collision_sums"), "5");
  schema::Store db(campaign, {.read_only = true, .create = false});
  for (const fs::path& file : *runs_) {
    schema::Store store(file, {.read_only = true, .create = false});
    schema::Statement id = store.prepare("SELECT run_id FROM runs");
    ASSERT_TRUE(id.step());
    schema::Statement key = db.prepare("SELECT run FROM runs WHERE run_id = ?1");
    key.bind(1, std::string_view(id.column_text(0)));
    ASSERT_TRUE(key.step());
    const auto merged = schema::stored_collision_sums(db, key.column_int(0), 30, 16);
    ASSERT_TRUE(merged.has_value());
    expect_same_bits(*merged, *schema::stored_collision_sums(store, only_run(store), 30, 16));
  }
}

// `tables`, `fit` and `report cost` print and write the same bytes from the stored sums (run
// stores and campaign database) as from the rows (the sums removed, or a store of version 10,
// read as it is and merged after its migration).
TEST_F(CollisionSums, CommandsGiveTheSameBytesEitherWay) {
  const fs::path without = copy("without", remove_sums);
  const fs::path older = copy("older", make_version_10);
  EXPECT_EQ(test_support::scalar(older / "runs" / "run-0.sqlite", "PRAGMA user_version"), "10");
  // Merged, the older stores migrate (to empty sums) and the merge sums their rows.
  const fs::path migrated = dir_->path() / "migrated";
  fs::create_directories(migrated);
  {
    schema::Store db(migrated / "campaign.sqlite");
    for (const fs::path& run : *runs_) {
      const fs::path store = migrated / run.filename();
      fs::copy_file(older / "runs" / run.filename(), store);
      schema::merge_store(db, store);
    }
  }
  EXPECT_EQ(
      test_support::scalar(migrated / "campaign.sqlite", "SELECT count(*) FROM collision_sums"),
      "5");
  struct Output {
    std::string tables, fit, report;
  };
  // On `inputs` inside `folder`, the folder's path taken out of what they print and write, so
  // that the same stores in another folder give the same text.
  auto outputs = [&](const fs::path& folder, const std::vector<std::string>& inputs) {
    auto local = [&](std::string text) {
      const std::string prefix = folder.string();
      for (std::size_t at = text.find(prefix); at != std::string::npos; at = text.find(prefix))
        text.erase(at, prefix.size());
      return text;
    };
    auto command = [&](std::vector<std::string> head, const std::vector<std::string>& tail) {
      auto at = head.begin() + (head.front() == "report" ? 2 : 1);
      for (const std::string& input : inputs) at = head.insert(at, (folder / input).string()) + 1;
      head.insert(head.end(), tail.begin(), tail.end());
      const auto result = run_spinshear(head, folder);
      EXPECT_EQ(result.exit_code, 0) << result.all();
      return local(result.out);
    };
    Output o;
    command({"tables"}, {"--out", (folder / "t").string()});
    std::set<fs::path> tables;
    for (const auto& entry : fs::directory_iterator(folder / "t")) tables.insert(entry.path());
    for (const fs::path& table : tables)
      o.tables += table.filename().string() + "\n" + local(read_text(table));
    o.fit = command({"fit"}, {"--json"}) + command({"fit"}, {});
    o.report = command({"report", "cost"}, {"--out", (folder / "r").string()}) +
               local(read_text(folder / "r" / "cost.csv"));
    fs::remove_all(folder / "t");
    fs::remove_all(folder / "r");
    return o;
  };
  std::vector<std::string> run_stores;
  for (const fs::path& run : *runs_) run_stores.push_back("runs/" + run.filename().string());
  const std::vector<std::string> database = {"campaign.sqlite"};
  const Output stored = outputs(dir_->path() / "stored", run_stores);
  EXPECT_NE(stored.tables.find("figure4.csv"), std::string::npos);
  EXPECT_NE(stored.tables.find("figure3.csv"), std::string::npos);
  for (const fs::path& folder : {without, older}) {
    SCOPED_TRACE(folder.string());
    const Output other = outputs(folder, run_stores);
    EXPECT_EQ(other.tables, stored.tables);
    EXPECT_EQ(other.fit, stored.fit);
    EXPECT_EQ(other.report, stored.report);
  }
  // The campaign databases: the sums copied by merge, and summed by merge from the rows.
  const Output merged = outputs(dir_->path() / "stored", database);
  const Output summed = outputs(migrated, database);
  EXPECT_EQ(summed.tables, merged.tables);
  EXPECT_EQ(summed.fit, merged.fit);
  EXPECT_EQ(summed.report, merged.report);
  // And the database with its sums removed.
  {
    schema::Store db(migrated / "campaign.sqlite");
    for (const char* table : schema::kCollisionSumTables)
      db.execute(std::string("DELETE FROM ") + table);
  }
  const Output rows = outputs(migrated, database);
  EXPECT_EQ(rows.tables, merged.tables);
  EXPECT_EQ(rows.fit, merged.fit);
  EXPECT_EQ(rows.report, merged.report);
  // The older stores were read as they are: still version 10.
  EXPECT_EQ(test_support::scalar(older / "runs" / "run-0.sqlite", "PRAGMA user_version"), "10");
}

}  // namespace
