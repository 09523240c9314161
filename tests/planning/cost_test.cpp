// Cost estimates: the measured speed is real and positive, and the model scales with N × steps.
#include "spinshear/planning/cost.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "support/campaigns.hpp"

namespace spinshear::runner {
namespace {

using namespace planning;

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
  const Campaign c = test_support::parse(R"(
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
  const Campaign c = test_support::parse(R"(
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
    EXPECT_GT(m.seconds, 0.03);  // half of its share of the budget: the warm-up
    EXPECT_GT(m.particle_steps_per_second, 1e5);
    EXPECT_NEAR(m.particle_steps_per_second,
                static_cast<double>(m.steps) * static_cast<double>(m.particles) / m.seconds,
                1e-6 * m.particle_steps_per_second);
    // The window ran as the run records it: collisions tracked and their rows stored.
    EXPECT_EQ(m.window_recording, "collisions, g(r)");
    EXPECT_GT(m.window_steps, 0u);
    EXPECT_GT(m.window_collisions, 0u);
    EXPECT_NEAR(
        m.window_particle_steps_per_second,
        static_cast<double>(m.window_steps) * static_cast<double>(m.particles) / m.window_seconds,
        1e-6 * m.window_particle_steps_per_second);
    EXPECT_GT(m.setup_seconds_per_particle, 0.0);
  }
}

// A run's cost is its set-up, its warm-up at the plain speed and its window at the window's.
TEST(CostModel, WarmUpAndWindowHaveTheirOwnSpeeds) {
  const Campaign c = test_support::parse(R"(
[campaign]
seed = 1
[scene]
box = 20
warmup_time = 10.0
measure_time = 30.0
[grid]
nu = [0.5]
mu = [0.3]
gamma_dot = [1e-2]
)");
  RateMeasurement m;
  m.nu = 0.5;
  m.particle_steps_per_second = 4e7;
  m.window_particle_steps_per_second = 1e7;
  m.setup_seconds_per_particle = 1e-4;
  const CostModel model({m});
  const PlannedRun& run = c.runs.front();
  ASSERT_EQ(run.spec.protocol.warmup_steps, 1000u);
  ASSERT_EQ(run.spec.protocol.measure_steps, 3000u);
  const double n = static_cast<double>(run.particle_count());
  EXPECT_DOUBLE_EQ(model.seconds(run), n * 1e-4 + n * 1000 / 4e7 + n * 3000 / 1e7);
  m.window_particle_steps_per_second = 0;  // not measured: the window at the plain speed
  EXPECT_DOUBLE_EQ(CostModel({m}).seconds(run), n * 1e-4 + n * 4000 / 4e7);
}

// A campaign whose runs record into a store: the calibration's throw-away store is gone after.
TEST(Calibration, LeavesNoStoreBehind) {
  const Campaign c = test_support::parse(R"(
[campaign]
seed = 1
[scene]
box = 20
record = { collisions = true, samples = true }
[grid]
nu = [0.5]
mu = [0.3]
gamma_dot = [1e-2]
)");
  auto leftovers = [] {
    std::size_t n = 0;
    for (const auto& entry :
         std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
      if (entry.path().filename().string().starts_with("spinshear-calibration-" +
                                                       std::to_string(::getpid()) + "-"))
        ++n;
    return n;
  };
  const CostModel model = calibrate(c, CalibrationOptions{0.1, 1, 30.0});
  EXPECT_GT(model.measurements().front().window_sample_rows, 0u);
  EXPECT_EQ(leftovers(), 0u);
}

}  // namespace
}  // namespace spinshear::runner
