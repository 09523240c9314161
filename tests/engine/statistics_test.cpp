#include "spinshear/engine/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/engine/random.hpp"

namespace spinshear::engine {
namespace {

TEST(BlockAverage, UncorrelatedSeriesGivesTheNaiveError) {
  Random random(1, 99);
  std::vector<double> series(1 << 16);
  for (double& v : series) v = 2.0 + random.normal();
  const BlockEstimate e = block_average(series);
  EXPECT_NEAR(e.mean, 2.0, 4.0 / std::sqrt(static_cast<double>(series.size())));
  EXPECT_NEAR(e.standard_error, 1.0 / std::sqrt(static_cast<double>(series.size())), 0.15 / 256.0);
  EXPECT_TRUE(e.converged);
}

TEST(BlockAverage, CorrelatedSeriesNeedsLongerBlocks) {
  // AR(1) with φ = 0.95: the standard error is σ_x sqrt((1 + φ)/(1 − φ)/n).
  Random random(2, 99);
  const double phi = 0.95;
  std::vector<double> series(1 << 18);
  double x = 0;
  for (double& v : series) {
    x = phi * x + random.normal();
    v = x;
  }
  const BlockEstimate e = block_average(series);
  const double sigma_x = 1.0 / std::sqrt(1.0 - phi * phi);
  const double expected =
      sigma_x * std::sqrt((1.0 + phi) / (1.0 - phi) / static_cast<double>(series.size()));
  EXPECT_NEAR(e.standard_error, expected, 0.2 * expected);
  EXPECT_GE(e.block_length, 32u);
  EXPECT_GE(e.blocks, OnlineBlocking::kMinBlocks);
  EXPECT_NEAR(e.correlation_time, 0.5 * (1 + phi) / (1 - phi), 0.4 * 0.5 * (1 + phi) / (1 - phi));
}

TEST(BlockAverage, ShortSeriesIsFlaggedUnconverged) {
  std::vector<double> series = {1, 2, 3, 4, 5};
  const BlockEstimate e = block_average(series);
  EXPECT_DOUBLE_EQ(e.mean, 3.0);
  EXPECT_FALSE(e.converged);
}

std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed, double drift = 0.0) {
  Random random(seed, 98);
  std::vector<double> series(n);
  double x = 0;
  for (std::size_t i = 0; i < n; ++i) {
    x = phi * x + std::sqrt(1.0 - phi * phi) * random.normal();
    series[i] = x + drift * static_cast<double>(i) / static_cast<double>(n);
  }
  return series;
}

TEST(DriftTest, StationarySeriesPassAndTheStatisticIsAboutAStandardNormal) {
  // AR(1) windows of 4000 samples with correlation times of 1, 16 and 64 samples (up to one
  // block of the 62 the series keeps): |z| > 3 in at most 2 % of 300 windows each, and z has a
  // standard deviation near 1.
  for (const double tau : {1.0, 16.0, 64.0}) {
    int flagged = 0;
    double sum_sq = 0;
    for (std::uint64_t seed = 1; seed <= 300; ++seed) {
      const DriftTest t = drift_test(ar1(4000, std::exp(-1.0 / tau), seed));
      ASSERT_TRUE(t.stationary.has_value());
      flagged += *t.stationary ? 0 : 1;
      sum_sq += t.z * t.z;
      EXPECT_EQ(t.blocks, 62u);
    }
    const double sd = std::sqrt(sum_sq / 300.0);
    EXPECT_LE(flagged, 6) << "tau " << tau;
    EXPECT_GT(sd, 0.8) << "tau " << tau;
    EXPECT_LT(sd, 1.25) << "tau " << tau;
  }
}

TEST(DriftTest, ADriftOrADecayingTransientIsFound) {
  // A drift of 0.4 σ across 4000 samples of white noise is 0.27 σ between the thirds (of 20
  // blocks of 64), against a standard error of sqrt(2 / 1280) σ = 0.040 σ: z ≈ 6.7.
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const DriftTest t = drift_test(ar1(4000, 0.0, seed, 0.4));
    found += t.stationary && !*t.stationary ? 1 : 0;
    EXPECT_GT(t.difference, 0.0);
  }
  EXPECT_GE(found, 45);
  // A warm-up transient that decays over the first tenth of the window: flagged although its
  // residuals about a line through the whole window would hide it.
  std::vector<double> series = ar1(4000, 0.5, 3);
  for (std::size_t i = 0; i < series.size(); ++i)
    series[i] += 3.0 * std::exp(-static_cast<double>(i) / 150.0);
  const DriftTest t = drift_test(series);
  ASSERT_TRUE(t.stationary.has_value());
  EXPECT_FALSE(*t.stationary);
  EXPECT_LT(t.z, -3.0);
}

TEST(DriftTest, ConstantSeriesDoNotDriftAndShortOnesAreNotTested) {
  const DriftTest zero = drift_test(std::vector<double>(1000, 0.0));
  EXPECT_EQ(zero.z, 0.0);
  EXPECT_TRUE(zero.stationary.value_or(false));
  const DriftTest shorter = drift_test({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  EXPECT_FALSE(shorter.stationary.has_value());
  EXPECT_EQ(shorter.blocks, 11u);
  // The block estimate of a whole series carries its drift test.
  EXPECT_TRUE(block_average(ar1(1000, 0.0, 9)).drift.stationary.has_value());
}

TEST(DriftSeries, KeepsBetweenOneAndTwoTimesItsBlocksInTimeOrder) {
  DriftSeries series;
  for (int i = 0; i < 1000; ++i) series.add(static_cast<double>(i));
  EXPECT_EQ(series.count(), 1000u);
  EXPECT_GE(series.block_sums_.size(), DriftSeries::kBlocks);
  EXPECT_LT(series.block_sums_.size(), 2 * DriftSeries::kBlocks);
  // Blocks of 16: the first holds samples 0..15, the last complete one ends before 1000.
  EXPECT_EQ(series.pending_.block_length, 16u);
  EXPECT_DOUBLE_EQ(series.block_sums_.front(), 120.0);
  EXPECT_EQ(series.block_sums_.size() * 16 + series.pending_.count, 1000u);
}

TEST(Random, SameSeedSameStreamDifferentPurposeDifferentStream) {
  Random a(7, 1), b(7, 1), c(7, 2);
  for (int k = 0; k < 100; ++k) {
    const auto va = a.next();
    EXPECT_EQ(va, b.next());
    EXPECT_NE(va, c.next());
  }
}

}  // namespace
}  // namespace spinshear::engine
