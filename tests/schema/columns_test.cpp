// A store's tables read into columns (schema/columns.hpp): the same values, bit for bit, as
// the tables and the view collisions_derived show them through plain SQL, for runs of both
// collision precisions in one campaign database, a run at a time and in the runs' order.
#include "spinshear/schema/columns.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <span>
#include <string>
#include <vector>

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
      return !c.missing.empty() && c.missing.at(row) ? "NULL" : std::to_string(c.integers.at(row));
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

// A column's values as bits (NaN equals NaN), to compare two reads element for element.
std::vector<std::uint64_t> bits_of(const ColumnData& c) {
  std::vector<std::uint64_t> bits;
  for (const std::int64_t v : c.integers) bits.push_back(std::bit_cast<std::uint64_t>(v));
  for (const double v : c.reals) bits.push_back(std::bit_cast<std::uint64_t>(v));
  return bits;
}

void expect_same(const ColumnTable& a, const ColumnTable& b, const std::string& what) {
  ASSERT_EQ(a.rows, b.rows) << what;
  ASSERT_EQ(a.columns.size(), b.columns.size()) << what;
  for (std::size_t k = 0; k < a.columns.size(); ++k) {
    const ColumnData &x = a.columns[k], &y = b.columns[k];
    EXPECT_EQ(x.name, y.name) << what;
    EXPECT_EQ(x.kind, y.kind) << what;
    EXPECT_EQ(x.unit, y.unit) << what;
    EXPECT_EQ(bits_of(x).size(), a.rows) << what << ": " << x.name;
    EXPECT_EQ(bits_of(x), bits_of(y)) << what << ": " << x.name;
  }
}

TEST_F(Columns, CollisionsReadByManyThreadsAreTheOneThreadReadElementForElement) {
  Store store = open();
  const std::vector<std::int64_t> runs = run_keys(store);
  CollisionReadOptions one_thread;
  one_thread.threads = 1;
  const ColumnTable one = read_collisions(store, runs, one_thread);
  ASSERT_GT(one.rows, 100u);
  // Both runs' rows, in the runs' order and engine order within each.
  const auto& run = one.find("run")->integers;
  const auto& id = one.find("collision_id")->integers;
  EXPECT_EQ(run.front(), runs[0]);
  EXPECT_EQ(run.back(), runs[1]);
  for (std::size_t r = 1; r < one.rows; ++r)
    ASSERT_TRUE(run[r] > run[r - 1] || (run[r] == run[r - 1] && id[r] > id[r - 1])) << r;
  // Slices of 1, 37 rows and the default, on more threads than slices and fewer.
  for (const unsigned threads : {2u, 3u, 8u})
    for (const std::size_t slice_rows : {std::size_t{1}, std::size_t{37}, std::size_t{0}}) {
      CollisionReadOptions many;
      many.threads = threads;
      many.slice_rows = slice_rows;
      expect_same(read_collisions(store, runs, many), one,
                  fmt::format("{} threads, slices of {}", threads, slice_rows));
    }
  // The runs in another order: their rows in that order.
  const std::vector<std::int64_t> reversed = {runs[1], runs[0]};
  CollisionReadOptions many;
  many.threads = 3;
  many.slice_rows = 50;
  const ColumnTable back = read_collisions(store, reversed, many);
  const ColumnTable first = read_collisions(store, std::span(runs).first(1), one_thread);
  ASSERT_EQ(back.rows, one.rows);
  const auto& back_ids = back.find("collision_id")->integers;
  const std::size_t second_rows = one.rows - first.rows;
  EXPECT_TRUE(
      std::equal(back_ids.begin(), back_ids.begin() + second_rows, id.begin() + first.rows));
  EXPECT_TRUE(std::equal(back_ids.begin() + second_rows, back_ids.end(), id.begin()));
  // Only the columns asked for, in the order asked, the same values.
  many.columns = {"beta", "run", "theta_undefined", "pre_kx"};
  const ColumnTable some = read_collisions(store, runs, many);
  ASSERT_EQ(some.columns.size(), 4u);
  for (const auto& c : some.columns) EXPECT_EQ(bits_of(c), bits_of(*one.find(c.name))) << c.name;
  EXPECT_EQ(some.columns[0].name, "beta");
  EXPECT_EQ(some.columns[2].name, "theta_undefined");
  many.columns = {"theta", "phi"};
  EXPECT_THROW(read_collisions(store, runs, many), std::invalid_argument);
  many.columns = {"theta", "theta"};
  EXPECT_THROW(read_collisions(store, runs, many), std::invalid_argument);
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
  EXPECT_THROW(read_table(store, "no_such_table", runs), std::invalid_argument);
  EXPECT_THROW(read_table(store, "runs; DROP TABLE runs", runs), std::invalid_argument);
}

}  // namespace
}  // namespace spinshear::schema
