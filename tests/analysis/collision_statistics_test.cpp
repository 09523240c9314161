// Collision statistics of physics.md §8 by SQL: synthetic rows with hand-computed answers, exact
// pooling, and a real executed run checked against a direct computation from its rows.
#include "spinshear/analysis/collision_statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <numeric>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/store.hpp"
#include "support/csv.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace sa = spinshear::analysis;
namespace test_support = spinshear::test_support;
namespace schema = spinshear::schema;
using test_support::TempDir;

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

struct SyntheticCollision {
  double theta_degrees;  // of the pre state; NaN: xi_n <= 0
  double beta;           // NaN: incomplete (no post state)
  int interference;
  bool zero_tangential = false;  // xi_t = 0: theta = 0, beta undefined
};

// Writes collisions with known ϑ and β: ξ_n = 1, ξ_t = tan ϑ, ξ̌_t = −β ξ_t.
void insert_collisions(schema::Store& store, std::int64_t run,
                       const std::vector<SyntheticCollision>& rows) {
  schema::Statement insert = store.prepare(
      "INSERT INTO collision_rows_double (run, i, j, first_step, last_step, pre_kx, pre_ky, "
      "pre_xi_n, "
      "pre_xi_t, "
      "post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete, theta) "
      "VALUES (?1, 0, 1, ?2, ?2 + 10, 1, 0, ?3, ?4, ?5, ?6, ?7, ?8, 0.01, ?9, ?10, ?11)");
  std::int64_t step = 100;
  for (const SyntheticCollision& c : rows) {
    const bool angle = std::isfinite(c.theta_degrees);
    const double xi_n = angle ? 1.0 : -0.5;
    const double xi_t =
        c.zero_tangential ? 0.0 : (angle ? std::tan(c.theta_degrees * kDegree) : 0.3);
    const bool complete = std::isfinite(c.beta) || c.zero_tangential;
    insert.bind(1, run).bind(2, step++).bind(3, xi_n).bind(4, xi_t);
    if (complete) {
      insert.bind(5, 1.0).bind(6, 0.0).bind(7, -xi_n).bind(
          8, c.zero_tangential ? 0.1 : -c.beta * xi_t);
    } else {
      insert.bind_null(5).bind_null(6).bind_null(7).bind_null(8);
    }
    insert.bind(9, std::int64_t{c.interference}).bind(10, std::int64_t{complete ? 1 : 0});
    if (angle)
      insert.bind(11, std::atan(std::abs(xi_t) / xi_n));
    else
      insert.bind_null(11);
    insert.run();
  }
}

const std::vector<SyntheticCollision> kRows = {
    // bin 0 of 3 ([0°, 30°)): β 0.2 and 0.4, one incomplete, one with ξ_t = 0
    {10, 0.2, 0},
    {10, 0.4, 1},
    {12, NAN, 1},
    {0, NAN, 2, true},
    // bin 1 ([30°, 60°)): β −0.5, −0.1, 0
    {45, -0.5, 1},
    {45, -0.1, 3},
    {50, 0.0, 1},
    // bin 2 ([60°, 90°]): β −0.9
    {80, -0.9, 0},
    // ξ_n ≤ 0: no ϑ
    {NAN, -0.3, 2}};

}  // namespace

TEST(CollisionStatistics, SyntheticRowsGiveTheHandComputedBins) {
  TempDir dir;
  const auto file = dir / "synthetic.sqlite";
  {
    schema::Store store(file);
    const auto run = test_support::insert_synthetic_run(store, "synthetic-1", 0.7, 0.3, 1e-2, 0.0);
    insert_collisions(store, run, kRows);
  }
  const sa::Campaign campaign = sa::load_campaign({file}, {3, true, 16, "", {}});
  ASSERT_EQ(campaign.runs.size(), 1u);
  ASSERT_TRUE(campaign.runs[0].collisions.has_value());
  const sa::RunCollisions& c = *campaign.runs[0].collisions;
  EXPECT_EQ(c.total, 9u);
  EXPECT_EQ(c.undefined_angle, 1u);
  EXPECT_EQ(c.incomplete, 1u);
  ASSERT_EQ(c.angle_bins.size(), 3u);
  EXPECT_EQ(c.angle_bins[0].angle_count, 4u);
  EXPECT_EQ(c.angle_bins[0].roughness_count, 2u);  // incomplete and ξ_t = 0 have no β
  EXPECT_EQ(c.angle_bins[1].angle_count, 3u);
  EXPECT_EQ(c.angle_bins[2].angle_count, 1u);

  const sa::ImpactAngleStatistics s = sa::impact_angle_statistics({&c});
  const double w = 0.5 * std::numbers::pi / 3.0;
  EXPECT_EQ(s.with_angle, 8u);
  EXPECT_EQ(s.roughness_samples, 6u);
  EXPECT_NEAR(s.bins[0].roughness_mean, 0.3, 1e-14);
  EXPECT_NEAR(s.bins[0].roughness_std, std::sqrt(0.02), 1e-14);
  EXPECT_NEAR(s.bins[0].roughness_mean_error_independent, std::sqrt(0.02 / 2.0), 1e-14);
  EXPECT_NEAR(s.bins[1].roughness_mean, -0.2, 1e-14);
  EXPECT_NEAR(s.bins[1].roughness_std, std::sqrt(0.07), 1e-14);
  EXPECT_NEAR(s.bins[2].roughness_mean, -0.9, 1e-14);
  EXPECT_TRUE(std::isnan(s.bins[2].roughness_std));  // one sample has no spread
  EXPECT_NEAR(s.bins[0].density, 4.0 / (8.0 * w), 1e-14);
  EXPECT_NEAR(s.bins[1].density, 3.0 / (8.0 * w), 1e-14);
  EXPECT_NEAR(s.bins[2].density_error_independent, 1.0 / (8.0 * w), 1e-14);
  double integral = 0.0;
  for (const auto& bin : s.bins) integral += bin.density * w;
  EXPECT_NEAR(integral, 1.0, 1e-14);
  // β̄ = Σ β̄_b P_b w = (4·0.3 + 3·(−0.2) + 1·(−0.9)) / 8.
  EXPECT_NEAR(s.mean_roughness, -0.0375, 1e-14);
  // Its independent-collision error: the within-bin part and the between-bin part of the
  // multinomial weights P_b w = n_b / N.
  const double between = (4.0 / 8.0) * std::pow(0.3 + 0.0375, 2) +
                         (3.0 / 8.0) * std::pow(-0.2 + 0.0375, 2) +
                         (1.0 / 8.0) * std::pow(-0.9 + 0.0375, 2);
  EXPECT_NEAR(s.mean_roughness_error_independent,
              std::sqrt(std::pow(4.0 / 8.0, 2) * 0.02 / 2.0 + std::pow(3.0 / 8.0, 2) * 0.07 / 3.0 +
                        between / 8.0),
              1e-14);
  // Robust estimators: the regression −Σ ξ̌_t ξ_t / Σ ξ_t² (ξ̌_t = −β ξ_t here, so Σ β ξ_t² / Σ ξ_t²)
  // and the median, and the ξ_t²-weighted β̄_w over every collision with β.
  EXPECT_NEAR(s.bins[0].roughness_regression, 0.3, 1e-12);  // equal ξ_t: the mean
  const double t50 = std::pow(std::tan(50 * kDegree), 2);
  EXPECT_NEAR(s.bins[1].roughness_regression, (-0.5 - 0.1 + 0.0 * t50) / (2.0 + t50), 1e-12);
  EXPECT_NEAR(s.bins[1].roughness_median, -0.1, 0.005);
  EXPECT_NEAR(s.bins[2].roughness_median, -0.9, 0.005);
  const double t10 = std::pow(std::tan(10 * kDegree), 2), t80 = std::pow(std::tan(80 * kDegree), 2);
  EXPECT_NEAR(s.weighted_roughness, (0.6 * t10 - 0.6 - 0.9 * t80) / (2.0 * t10 + 2.0 + t50 + t80),
              1e-12);

  const sa::InterferenceDistribution d = sa::interference_distribution({&c});
  ASSERT_EQ(d.bins.size(), 4u);  // n_int 0 … 3
  EXPECT_EQ(d.collisions, 9u);
  EXPECT_NEAR(d.bins[1].probability, 4.0 / 9.0, 1e-15);
  EXPECT_NEAR(d.bins[1].probability_error_independent, std::sqrt(4.0 / 9.0 * 5.0 / 9.0 / 9.0),
              1e-15);
  double total = 0.0;
  for (const auto& bin : d.bins) total += bin.probability;
  EXPECT_NEAR(total, 1.0, 1e-15);
  EXPECT_NEAR(d.mean, (0 * 2 + 1 * 4 + 2 * 2 + 3 * 1) / 9.0, 1e-15);
}

TEST(CollisionStatistics, PoolingRunsEqualsOneRunWithAllCollisions) {
  TempDir dir;
  const auto file = dir / "two.sqlite";
  const auto together = dir / "one.sqlite";
  const std::vector<SyntheticCollision> first(kRows.begin(), kRows.begin() + 5);
  const std::vector<SyntheticCollision> second(kRows.begin() + 5, kRows.end());
  {
    schema::Store store(file);
    insert_collisions(store, test_support::insert_synthetic_run(store, "a", 0.7, 0.3, 1e-2, 0.0),
                      first);
    insert_collisions(store, test_support::insert_synthetic_run(store, "b", 0.7, 0.3, 1e-2, 0.0),
                      second);
    schema::Store one(together);
    insert_collisions(one, test_support::insert_synthetic_run(one, "c", 0.7, 0.3, 1e-2, 0.0),
                      kRows);
  }
  const sa::Campaign two = sa::load_campaign({file}, {3, true, 16, "", {}});
  const sa::Campaign one = sa::load_campaign({together}, {3, true, 16, "", {}});
  ASSERT_EQ(two.runs.size(), 2u);
  const auto pooled =
      sa::impact_angle_statistics({&*two.runs[0].collisions, &*two.runs[1].collisions});
  const auto direct = sa::impact_angle_statistics({&*one.runs[0].collisions});
  ASSERT_EQ(pooled.bins.size(), direct.bins.size());
  for (std::size_t b = 0; b < pooled.bins.size(); ++b) {
    EXPECT_EQ(pooled.bins[b].collisions, direct.bins[b].collisions);
    EXPECT_NEAR(pooled.bins[b].roughness_mean, direct.bins[b].roughness_mean, 1e-14);
    if (direct.bins[b].roughness_samples > 1) {
      EXPECT_NEAR(pooled.bins[b].roughness_std, direct.bins[b].roughness_std, 1e-14);
    }
  }
  EXPECT_NEAR(pooled.mean_roughness, direct.mean_roughness, 1e-14);
  EXPECT_EQ(pooled.undefined_angle, 1u);
}

TEST(CollisionStatistics, RunsWithDifferentBinningsAreRefused) {
  sa::RunCollisions a, b;
  a.angle_bins.resize(3);
  b.angle_bins.resize(4);
  EXPECT_THROW(sa::impact_angle_statistics({&a, &b}), std::invalid_argument);
}

// A real run: the SQL reduction equals a direct computation from the raw rows, with ϑ and β
// derived here from pre_xi_n, pre_xi_t and post_xi_t (not from the theta column or the view).
TEST(CollisionStatistics, RealRunMatchesDirectComputationFromTheRows) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  spinshear::runner::ExecuteOptions options;
  options.checkpoint_seconds = 0;
  spinshear::runner::execute_run(test_support::tiny_spec(0.7, 0.3, 1e-2, 6.0), file, options);

  const std::size_t bins = 18;
  const sa::Campaign campaign = sa::load_campaign({file}, {bins, true, 16, "", {}});
  ASSERT_EQ(campaign.runs.size(), 1u);
  const sa::RunCollisions& c = campaign.runs[0].collisions.value();
  ASSERT_GT(c.total, 500u);

  std::vector<std::vector<double>> betas(bins);
  std::vector<std::uint64_t> angles(bins, 0);
  std::map<std::int64_t, std::uint64_t> interference;
  std::uint64_t rows = 0, undefined = 0;
  {
    schema::Store store(file, {.read_only = true});
    schema::Statement s = store.prepare(
        "SELECT pre_xi_n, pre_xi_t, post_xi_t, complete, interference FROM collisions");
    while (s.step()) {
      ++rows;
      ++interference[s.column_int(4)];
      const double xi_n = s.column_double(0), xi_t = s.column_double(1);
      if (!(xi_n > 0.0)) {
        ++undefined;
        continue;
      }
      const double theta = std::atan(std::abs(xi_t) / xi_n);
      const auto bin = std::min<std::size_t>(
          static_cast<std::size_t>(theta / (0.5 * std::numbers::pi / static_cast<double>(bins))),
          bins - 1);
      ++angles[bin];
      if (s.column_int(3) == 1 && xi_t != 0.0) betas[bin].push_back(-s.column_double(2) / xi_t);
    }
  }
  EXPECT_EQ(c.total, rows);
  EXPECT_EQ(c.undefined_angle, undefined);
  const auto stats = sa::impact_angle_statistics({&c});
  for (std::size_t b = 0; b < bins; ++b) {
    SCOPED_TRACE("bin " + std::to_string(b));
    EXPECT_EQ(c.angle_bins[b].angle_count, angles[b]);
    ASSERT_EQ(c.angle_bins[b].roughness_count, betas[b].size());
    if (betas[b].size() < 2) continue;
    const double n = static_cast<double>(betas[b].size());
    const double mean = std::accumulate(betas[b].begin(), betas[b].end(), 0.0) / n;
    double m2 = 0.0;
    for (double x : betas[b]) m2 += (x - mean) * (x - mean);
    const double scale = std::max(1.0, std::abs(mean));
    EXPECT_NEAR(stats.bins[b].roughness_mean, mean, 1e-12 * scale);
    EXPECT_NEAR(stats.bins[b].roughness_std, std::sqrt(m2 / (n - 1.0)),
                1e-9 * std::sqrt(m2 / (n - 1.0)));
  }
  // P(ϑ) integrates to 1 and P(n_int) sums to 1.
  double integral = 0.0;
  for (const auto& bin : stats.bins) integral += bin.density * (bin.theta_upper - bin.theta_lower);
  EXPECT_NEAR(integral, 1.0, 1e-12);
  const auto d = sa::interference_distribution({&c});
  double total = 0.0;
  for (const auto& bin : d.bins) {
    total += bin.probability;
    const auto it = interference.find(bin.interference);
    EXPECT_EQ(bin.collisions, it == interference.end() ? 0u : it->second);
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_GT(d.mean, 0.0);
  // g0 refitted from the pair_distribution rows agrees with the engine's g0 within their errors.
  const auto& run = campaign.runs[0];
  ASSERT_TRUE(run.g0_pair_distribution.has_value()) << run.g0_pair_distribution_note;
  const sa::Estimate g0 = run.raw("g0");
  ASSERT_TRUE(g0.available());
  EXPECT_NEAR(run.g0_pair_distribution->g0, g0.mean,
              4.0 * std::hypot(run.g0_pair_distribution->g0_error, g0.error));
}

// Correlated collisions: 16 blocks in time of 10 collisions each, every collision of a block
// with the same β (a cluster). The independent error sees 160 samples; the truth is 16 independent
// block values, whose standard error the block (jackknife) error reproduces exactly.
TEST(CollisionStatistics, BlockErrorsSeeCorrelatedCollisionsThatIndependentErrorsMiss) {
  TempDir dir;
  const auto file = dir / "clustered.sqlite";
  std::vector<double> block_beta;
  {
    schema::Store store(file);
    const auto run = test_support::insert_synthetic_run(store, "clustered", 0.8, 0.3, 1e-2, 0.0);
    schema::Statement insert = store.prepare(
        "INSERT INTO collision_rows_double (run, i, j, first_step, last_step, pre_kx, pre_ky, "
        "pre_xi_n, "
        "pre_xi_t, post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete, "
        "theta) VALUES (?1, 0, 1, ?2, ?2 + 5, 1, 0, 1.0, 1.0, 1, 0, -1.0, ?3, 0.01, ?4, 1, ?5)");
    for (int k = 0; k < 16; ++k) {
      const double beta = 0.1 * std::sin(1.7 * k) + 0.02 * k;
      block_beta.push_back(beta);
      for (int j = 0; j < 10; ++j)
        insert.bind(1, run)
            .bind(2, std::int64_t{100 + 10 * k + j})
            .bind(3, -beta)
            .bind(4, std::int64_t{k % 3 == 0 ? 1 : 0})
            .bind(5, std::numbers::pi / 4)
            .run();
    }
  }
  const sa::Campaign campaign = sa::load_campaign({file}, {3, true, 16, "", {}});
  const sa::RunCollisions& c = *campaign.runs.at(0).collisions;
  ASSERT_EQ(c.blocks.size(), 16u);
  for (const auto& block : c.blocks) EXPECT_EQ(block.bins[1].roughness_count, 10u);
  const sa::ImpactAngleStatistics s = sa::impact_angle_statistics({&c});
  double mean = 0.0, spread = 0.0;
  for (double b : block_beta) mean += b / 16.0;
  for (double b : block_beta) spread += (b - mean) * (b - mean) / 15.0;
  EXPECT_NEAR(s.mean_roughness, mean, 1e-12);
  EXPECT_EQ(s.error_units, 16u);
  EXPECT_NE(s.error_method.find("jackknife over 16 time blocks"), std::string::npos);
  EXPECT_NEAR(s.mean_roughness_error, std::sqrt(spread / 16.0), 1e-12);
  EXPECT_NEAR(s.bins[1].roughness_mean_error, std::sqrt(spread / 16.0), 1e-12);
  EXPECT_NEAR(s.bins[1].roughness_regression_error, std::sqrt(spread / 16.0), 1e-12);
  EXPECT_NEAR(s.weighted_roughness_error, std::sqrt(spread / 16.0), 1e-12);
  // The independent error is about √10 too small (it counts 160 samples, not 16).
  EXPECT_LT(s.mean_roughness_error_independent, 0.4 * s.mean_roughness_error);
  // P(n_int): the blocks with k % 3 == 0 have n_int = 1, the others 0: P(1) = 6/16 with the
  // block error of a proportion of 16 independent blocks, √(p (1 − p) / 15).
  const sa::InterferenceDistribution d = sa::interference_distribution({&c});
  EXPECT_NEAR(d.bins[1].probability, 6.0 / 16.0, 1e-15);
  EXPECT_NEAR(d.bins[1].probability_error, std::sqrt(6.0 / 16.0 * 10.0 / 16.0 / 15.0), 1e-12);
  EXPECT_LT(d.bins[1].probability_error_independent, 0.4 * d.bins[1].probability_error);
}

// The SQL views of the robust estimators (schema/sql, analysis migration) agree with the
// library on the synthetic rows: per 3° bin the mean, the regression −Σ ξ̌_t ξ_t / Σ ξ_t² and the
// median; per run the ξ_t²-weighted mean and the median.
TEST(CollisionStatistics, RobustEstimatorViewsAgreeWithTheLibrary) {
  TempDir dir;
  const auto file = dir / "views.sqlite";
  std::int64_t run = 0;
  {
    schema::Store store(file);
    run = test_support::insert_synthetic_run(store, "views-1", 0.7, 0.3, 1e-2, 0.0);
    insert_collisions(store, run, kRows);
    // What a run's completion does: the views read these per-run aggregates.
    schema::write_collision_aggregates(store, run);
  }
  const sa::Campaign campaign = sa::load_campaign({file}, {3, true, 16, "", {}});
  const sa::ImpactAngleStatistics s = sa::impact_angle_statistics({&*campaign.runs[0].collisions});
  schema::Store store(file);
  schema::Statement bin = store.prepare(
      "SELECT beta_samples, beta_mean, beta_regression, beta_median FROM "
      "collision_roughness_by_angle WHERE run = ?1 AND bin = (SELECT min(CAST(theta * 30 / "
      "1.5707963267948966 AS INTEGER), 29) FROM collisions WHERE run = ?1 AND "
      "abs(theta - 0.7853981633974483) < 1e-9 LIMIT 1)");  // the 3° bin of the two at 45°
  bin.bind(1, run);
  ASSERT_TRUE(bin.step());
  EXPECT_EQ(bin.column_int(0), 2);
  EXPECT_NEAR(bin.column_double(1), -0.3, 1e-14);
  EXPECT_NEAR(bin.column_double(2), -0.3, 1e-14);  // equal ξ_t: the mean
  EXPECT_NEAR(bin.column_double(3), -0.3, 1e-14);  // median of two: their mean
  schema::Statement whole = store.prepare(
      "SELECT beta_samples, beta_weighted, beta_median FROM collision_roughness_by_run "
      "WHERE run = ?1");
  whole.bind(1, run);
  ASSERT_TRUE(whole.step());
  // Every collision with β, the one with ξ_n ≤ 0 (β = −0.3, ξ_t = 0.3) included: the median of
  // {−0.9, −0.5, −0.3, −0.1, 0, 0.2, 0.4} is −0.1.
  EXPECT_EQ(whole.column_int(0), 7);
  EXPECT_NEAR(whole.column_double(2), -0.1, 1e-14);
  // Without that one, the weighted mean is the library's β̄_w.
  schema::Statement weighted = store.prepare(
      "SELECT -sum(post_xi_t * pre_xi_t) / sum(pre_xi_t * pre_xi_t) FROM collisions_derived "
      "WHERE run = ?1 AND beta IS NOT NULL AND theta IS NOT NULL");
  weighted.bind(1, run);
  ASSERT_TRUE(weighted.step());
  EXPECT_NEAR(weighted.column_double(0), s.weighted_roughness, 1e-12);
  schema::Statement structure =
      store.prepare("SELECT count(*) FROM structure_by_run WHERE run = ?1");
  structure.bind(1, run);
  ASSERT_TRUE(structure.step());
  EXPECT_EQ(structure.column_int(0), 1);
}
