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
