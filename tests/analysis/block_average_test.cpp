// The analysis reuses the engine's block averages (physics.md §6 error bars); this checks
// them on a series whose standard error is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "spinshear/engine/random.hpp"
#include "spinshear/engine/statistics.hpp"

TEST(BlockAverage, AutoregressiveSeriesHasTheKnownStandardError) {
  // x_{t+1} = φ x_t + ε_t, ε ~ N(0, s²): σ_x² = s²/(1 − φ²) and, for n ≫ correlation time,
  // the standard error of the mean is σ_x √((1 + φ)/((1 − φ) n)).
  const double phi = 0.9;
  const double noise = 1.0;
  const std::size_t n = std::size_t{1} << 20;
  const double sigma_x = noise / std::sqrt(1.0 - phi * phi);
  spinshear::engine::Random random(31415, 4);
  std::vector<double> series(n);
  double x = sigma_x * random.normal();  // start in the stationary distribution
  for (std::size_t t = 0; t < n; ++t) {
    series[t] = x;
    x = phi * x + noise * random.normal();
  }
  const double expected = sigma_x * std::sqrt((1.0 + phi) / ((1.0 - phi) * static_cast<double>(n)));
  const spinshear::engine::BlockEstimate estimate = spinshear::engine::block_average(series);
  EXPECT_NEAR(estimate.standard_error, expected, 0.25 * expected);
  EXPECT_NEAR(estimate.mean, 0.0, 4.0 * expected);
  EXPECT_TRUE(estimate.converged);
  EXPECT_GE(estimate.blocks, spinshear::engine::OnlineBlocking::kMinBlocks);
  // Integrated correlation time (1 + φ)/(2(1 − φ)) = 9.5 samples, shorter than a block.
  EXPECT_NEAR(estimate.correlation_time, 9.5, 0.5 * 9.5);
  EXPECT_GT(static_cast<double>(estimate.block_length), 9.5);
}
