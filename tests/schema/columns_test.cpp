// A store's tables read into columns (schema/columns.hpp): the same values, bit for bit, as
// the tables and the view collisions_derived show them through plain SQL, for runs of both
// collision precisions in one campaign database, a run at a time and in the runs' order.
#include "spinshear/schema/columns.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "spinshear/schema/collision_rows.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::dump;
using test_support::TempDir;

// A cell as test_support::dump writes it: NULL, an integer, a double as hexadecimal, a text.
std::string cell(const ColumnData& c, std::size_t row) {
  switch (c.kind) {
    case ColumnKind::integer:
      return c.missing.at(row) ? "NULL" : std::to_string(c.integers.at(row));
    case ColumnKind::real:
      return std::isnan(c.reals.at(row)) ? "NULL" : fmt::format("{:a}", c.reals.at(row));
    case ColumnKind::text:
      return c.missing.at(row) ? "NULL" : c.texts.at(row);
  }
  return "";
}

std::vector<std::string> rows_of(const ColumnTable& table, const std::vector<std::string>& names) {
  std::vector<std::string> rows;
  for (std::size_t r = 0; r < table.rows; ++r) {
    std::string row;
    for (const auto& name : names) {
      const ColumnData* c = table.find(name);
      if (c == nullptr) throw std::runtime_error("no column " + name);
      if (!row.empty()) row += '|';
      row += cell(*c, r);
    }
    rows.push_back(row);
  }
  return rows;
}

class Columns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    RunSpec single = test_support::small_spec(0.5);
    RunSpec full = test_support::small_spec(0.5);
    full.scene.seed = 12;
    full.record.collisions_in_double = true;
    test_support::build_campaign({single, full}, dir_->path(), campaign());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path campaign() { return dir_->path() / "campaign.sqlite"; }
  static Store open() {
    StoreOptions options;
    options.read_only = true;
    options.create = false;
    return Store(campaign(), options);
  }
  static TempDir* dir_;
};
TempDir* Columns::dir_ = nullptr;

TEST_F(Columns, CollisionsAreTheViewsValuesInEngineOrderForBothPrecisions) {
  Store store = open();
  const std::vector<std::int64_t> runs = run_keys(store);
  ASSERT_EQ(runs.size(), 2u);
  const ColumnTable collisions = read_collisions(store, runs);
  // Every column of the view, in its order (the run first, as the reader keys its rows).
  std::vector<std::string> names = {"run"};
  for (const auto& row :
       dump(campaign(), "SELECT name FROM pragma_table_info('collisions_derived')"))
    if (row != "run") names.push_back(row);
  ASSERT_EQ(names.size(), collisions.columns.size());
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(collisions.columns[k].name, names[k]);
  EXPECT_EQ(names.size(), 24u);
  std::string select;
  for (const auto& name : names) select += (select.empty() ? "" : ", ") + name;
  const auto expected =
      dump(campaign(), "SELECT " + select + " FROM collisions_derived ORDER BY run, collision_id");
  ASSERT_GT(expected.size(), 100u);
  EXPECT_EQ(rows_of(collisions, names), expected);
  EXPECT_EQ(collisions.find("pre_xi_n")->unit, "a/t");
  EXPECT_EQ(collisions.find("theta")->unit, "rad");
  EXPECT_EQ(collisions.find("friction_work")->unit, "m a^2/t^2");
  // The energy books are the engine's: friction takes energy in every sliding collision.
  const ColumnData& work = *collisions.find("friction_work");
  EXPECT_GT(*std::max_element(work.reals.begin(), work.reals.end()), 0.0);
  // One run alone: its rows and no other's.
  const std::int64_t second[] = {runs[1]};
  const ColumnTable one = read_collisions(store, second);
  EXPECT_EQ(
      one.rows,
      static_cast<std::size_t>(std::stoll(test_support::scalar(
          campaign(), "SELECT count(*) FROM collisions WHERE run = " + std::to_string(runs[1])))));
}

TEST_F(Columns, TablesReadEveryValueColumnOfTheChosenRuns) {
  Store store = open();
  const std::vector<std::int64_t> runs = run_keys(store);
  const std::vector<std::int64_t> reversed = {runs[1], runs[0]};
  const ColumnTable samples = read_table(store, "samples", reversed);
  EXPECT_EQ(rows_of(samples, {"run", "step", "strain", "sigma_plus", "T_t"}),
            dump(campaign(),
                 "SELECT run, step, strain, sigma_plus, T_t FROM samples ORDER BY run "
                 "DESC, step"));
  const ColumnTable summaries = read_table(store, "summaries", runs);
  EXPECT_EQ(summaries.find("observable")->kind, ColumnKind::text);
  EXPECT_EQ(summaries.find("blocks")->kind, ColumnKind::integer);
  EXPECT_EQ(rows_of(summaries, {"run", "observable", "unit", "mean", "stderr", "stationary"}),
            dump(campaign(),
                 "SELECT run, observable, unit, mean, stderr, stationary FROM "
                 "summaries ORDER BY run, observable"));
  const ColumnTable table = read_table(store, "runs", runs);
  EXPECT_EQ(table.rows, 2u);
  EXPECT_EQ(rows_of(table, {"run_id", "nu", "seed", "tau_scaled"}),
            dump(campaign(), "SELECT run_id, nu, seed, tau_scaled FROM runs ORDER BY run"));
  EXPECT_THROW(read_table(store, "collisions_derived", runs), std::invalid_argument);  // a view
  EXPECT_THROW(read_table(store, "runs; DROP TABLE runs", runs), std::invalid_argument);
}

}  // namespace
}  // namespace spinshear::schema
