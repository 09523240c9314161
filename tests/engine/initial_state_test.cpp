#include <gtest/gtest.h>

#include "spinshear/engine/simulation.hpp"
#include "support/brute_force.hpp"

namespace spinshear::engine {
namespace {

class Placement : public ::testing::TestWithParam<double> {};

TEST_P(Placement, NoOverlapAtStepZero) {
  Scene s;
  s.nu = GetParam();
  s.box = s.nu > 0.8 ? 60.0 : 30.0;  // dense states need room for defects (docs/engine.md)
  s.seed = 11;
  Simulation sim(s);
  EXPECT_EQ(sim.size(), s.particle_count());
  EXPECT_TRUE(test_support::brute_pairs(sim, 2.0).empty())
      << "overlapping pairs at step 0, nu " << s.nu;
  EXPECT_GE(sim.placement().min_distance, 2.0);
  for (std::size_t i = 0; i < sim.size(); ++i) {
    EXPECT_GE(sim.particles().x[i], 0.0);
    EXPECT_LT(sim.particles().x[i], s.box);
    EXPECT_GE(sim.particles().y[i], 0.0);
    EXPECT_LT(sim.particles().y[i], s.box);
  }
}

INSTANTIATE_TEST_SUITE_P(AreaFractions, Placement,
                         ::testing::Values(0.05, 0.3, 0.7, 0.8, 0.82, 0.85));

TEST(Placement, ImpossibleDensePackingIsAClearError) {
  Scene s;
  s.nu = 0.85;
  s.box = 8.0;
  try {
    Simulation sim(s);
    FAIL() << "17 disks at nu = 0.85 in an 8 a box should not fit";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "nu");
    EXPECT_NE(std::string(e.what()).find("larger box"), std::string::npos) << e.what();
  }
}

TEST(InitialVelocities, LinearProfileZeroPeculiarMomentumAndSlavedSpin) {
  Scene s;
  s.nu = 0.5;
  s.box = 40.0;
  s.gamma_dot = 0.01;
  Simulation sim(s);
  const auto& p = sim.particles();
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    cx += p.vx[i] - s.gamma_dot * (p.y[i] - 0.5 * s.box);
    cy += p.vy[i];
    EXPECT_EQ(p.omega[i], -0.5 * s.gamma_dot);
  }
  EXPECT_NEAR(cx / static_cast<double>(sim.size()), 0.0, 1e-15);
  EXPECT_NEAR(cy / static_cast<double>(sim.size()), 0.0, 1e-15);
}

}  // namespace
}  // namespace spinshear::engine
