// Cost estimates: the measured speed is real and positive, and the model scales with N × steps.
#include "spinshear/runner/cost.hpp"

#include <gtest/gtest.h>

#include "campaign_text.hpp"

namespace spinshear::runner {
namespace {

TEST(CostModel, InterpolatesLinearlyInNuAndIsFlatOutside) {
  RateMeasurement low, high;
  low.nu = 0.2;
  low.particle_steps_per_second = 1e8;
  high.nu = 0.6;
  high.particle_steps_per_second = 5e7;
  const CostModel model({high, low});
  EXPECT_DOUBLE_EQ(model.rate_at(0.1), 1e8);
  EXPECT_DOUBLE_EQ(model.rate_at(0.4), 7.5e7);
  EXPECT_DOUBLE_EQ(model.rate_at(0.8), 5e7);
  EXPECT_THROW(CostModel({}), std::invalid_argument);
}

TEST(CostModel, CostIsParticleStepsOverTheRate) {
  const Campaign c = testing::parse(R"(
[campaign]
seed = 1
[scene]
box = 20
[grid]
nu = [0.3, 0.6]
mu = [0.3]
gamma_dot = [1e-2]
)");
  const CostModel model = CostModel::fixed(2e7);
  double total = 0;
  for (const auto& run : c.runs) {
    EXPECT_DOUBLE_EQ(model.seconds(run), run.particle_steps() / 2e7);
    total += run.particle_steps() / 2e7;
  }
  EXPECT_DOUBLE_EQ(model.seconds(c), total);
  EXPECT_DOUBLE_EQ(c.particle_steps(), total * 2e7);
}

TEST(Calibration, MeasuresAPositiveSpeedAtEachDensity) {
  const Campaign c = testing::parse(R"(
[campaign]
seed = 1
[scene]
box = 100
record = { collisions = true }
[grid]
nu = [0.2, 0.5, 0.7]
mu = [0.3]
gamma_dot = [1e-2]
)");
  const CostModel model = calibrate(c, CalibrationOptions{0.15, 2, 30.0});
  ASSERT_EQ(model.measurements().size(), 2u) << "at most max_densities, spread over the range";
  EXPECT_EQ(model.measurements().front().nu, 0.2);
  EXPECT_EQ(model.measurements().back().nu, 0.7);
  for (const auto& m : model.measurements()) {
    // The box is capped for the calibration, but keeps about 500 disks.
    EXPECT_LT(m.box, 100.0);
    EXPECT_NEAR(static_cast<double>(m.particles), 500.0, 1.0);
    EXPECT_GT(m.steps, 100u);
    EXPECT_GT(m.seconds, 0.05);
    EXPECT_GT(m.particle_steps_per_second, 1e5);
    EXPECT_TRUE(m.tracked_collisions);
    EXPECT_NEAR(m.particle_steps_per_second,
                static_cast<double>(m.steps) * static_cast<double>(m.particles) / m.seconds,
                1e-6 * m.particle_steps_per_second);
  }
}

}  // namespace
}  // namespace spinshear::runner
