// Every ```sql block of docs/schema.md runs against a small real campaign store and returns
// rows, and the distributions it computes are normalised: the cookbook cannot rot.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <regex>

#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/merge.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::TempDir;

std::vector<std::string> sql_blocks(const std::string& markdown) {
  std::vector<std::string> blocks;
  std::size_t at = 0;
  while ((at = markdown.find("```sql\n", at)) != std::string::npos) {
    const std::size_t start = at + 7, end = markdown.find("```", start);
    if (end == std::string::npos) break;
    blocks.push_back(markdown.substr(start, end - start));
    at = end + 3;
  }
  return blocks;
}

using Row = std::map<std::string, std::string>;

// The rows of `sql` by column name, read-only.
std::vector<Row> query(const std::filesystem::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* s = nullptr;
  const char* tail = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, &tail) != SQLITE_OK) {
    const std::string message = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error(message);
  }
  EXPECT_EQ(std::regex_replace(std::string(tail), std::regex("\\s+"), ""), "")
      << "one statement per block";
  std::vector<Row> rows;
  int rc;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    Row row;
    for (int c = 0; c < sqlite3_column_count(s); ++c)
      row[sqlite3_column_name(s, c)] = test_support::exact_text(s, c);
    rows.push_back(row);
  }
  const std::string message = sqlite3_errmsg(db);
  sqlite3_finalize(s);
  sqlite3_close(db);
  if (rc != SQLITE_DONE) throw std::runtime_error(message);
  return rows;
}

double value(const Row& row, const std::string& column) {
  const std::string& text = row.at(column);
  return text == "NULL" ? NAN : std::strtod(text.c_str(), nullptr);
}

class Cookbook : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    RunSpec a = test_support::small_spec(2.0);
    RunSpec b = a;
    b.scene.mu = 0.5;
    b.scene.tau = 1.0 * b.scene.gamma_dot * b.scene.gamma_dot;
    b.torque_form = TorqueForm::tau_scaled;
    execute_run(a, *dir_ / "a.sqlite");
    execute_run(b, *dir_ / "b.sqlite");
    Store campaign(*dir_ / "campaign.sqlite");
    merge_store(campaign, *dir_ / "a.sqlite");
    merge_store(campaign, *dir_ / "b.sqlite");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path campaign() { return *dir_ / "campaign.sqlite"; }
  static std::filesystem::path run_file() { return *dir_ / "a.sqlite"; }
  static std::vector<std::string> blocks() {
    return sql_blocks(test_support::read_text(SPINSHEAR_SCHEMA_DOC));
  }
  static const std::string& block_with(const std::string& marker) {
    static const std::vector<std::string> all = blocks();
    for (const auto& b : all)
      if (b.find(marker) != std::string::npos) return b;
    throw std::runtime_error("no cookbook query contains " + marker);
  }
  static TempDir* dir_;
};
TempDir* Cookbook::dir_ = nullptr;

TEST_F(Cookbook, EveryQueryRunsAndReturnsRowsOnACampaignAndOnARunFile) {
  const auto all = blocks();
  ASSERT_GE(all.size(), 10u);
  for (const auto& sql : all) {
    SCOPED_TRACE(sql);
    std::vector<Row> rows;
    ASSERT_NO_THROW(rows = query(campaign(), sql));
    EXPECT_FALSE(rows.empty());
    ASSERT_NO_THROW(rows = query(run_file(), sql));
    EXPECT_FALSE(rows.empty());
  }
}

TEST_F(Cookbook, DistributionsAreNormalisedPerRun) {
  std::map<std::string, double> probability, density;
  for (const Row& row : query(campaign(), block_with("AS n_int")))
    probability[row.at("run")] += value(row, "probability");
  for (const Row& row : query(campaign(), block_with("AS density")))
    density[row.at("run")] += value(row, "density") * std::numbers::pi / 40;
  ASSERT_EQ(probability.size(), 2u);
  ASSERT_EQ(density.size(), 2u);
  for (const auto& [run, p] : probability) EXPECT_NEAR(p, 1.0, 1e-12) << run;
  for (const auto& [run, p] : density) EXPECT_NEAR(p, 1.0, 1e-12) << run;
}

TEST_F(Cookbook, BetaBarIsTheCountWeightedMeanOfTheBinnedBeta) {
  std::map<std::string, std::pair<double, double>> weighted;  // run → (Σ n β̄(ϑ), Σ n)
  for (const Row& row : query(campaign(), block_with("AS beta_sd"))) {
    auto& [sum, n] = weighted[row.at("run")];
    sum += value(row, "collisions") * value(row, "beta_mean");
    n += value(row, "collisions");
    EXPECT_GE(value(row, "beta_sd"), 0.0);
  }
  const auto bars = query(campaign(), block_with("AS beta_bar"));
  ASSERT_EQ(bars.size(), 2u);
  for (const Row& row : bars) {
    const auto& [sum, n] = weighted.at(row.at("run"));
    EXPECT_EQ(value(row, "collisions"), n);
    EXPECT_NEAR(value(row, "beta_bar"), sum / n, 1e-12);
  }
}

TEST_F(Cookbook, TheSliceTakesOnlyItsRunsAndTheRateCountsEveryCollision) {
  for (const Row& row : query(campaign(), block_with("r.nu_requested = 0.7 AND r.mu = 0.3")))
    EXPECT_EQ(row.at("runs"), "1");
  const auto rates = query(campaign(), block_with("AS rate_per_strain"));
  ASSERT_EQ(rates.size(), 2u);
  for (const Row& row : rates) {
    EXPECT_GT(value(row, "collisions"), 100);
    EXPECT_NEAR(value(row, "rate_per_strain") * value(row, "gamma_dot"),
                value(row, "rate_per_time"), 1e-12);
  }
  const auto stresses = query(campaign(), block_with("FROM runs_bagnold"));
  ASSERT_EQ(stresses.size(), 2u);
  EXPECT_NEAR(value(stresses[0], "tau_scaled") + value(stresses[1], "tau_scaled"), 1.0, 1e-12);
  for (const Row& row : stresses) EXPECT_GT(value(row, "sigma_plus_tilde"), 0.0);
}

}  // namespace
}  // namespace spinshear::schema
