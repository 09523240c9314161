#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "spinshear/engine/simulation.hpp"
#include "support/brute_force.hpp"
#include "support/test_names.hpp"

namespace spinshear::engine {
namespace {

void expect_forces_match_brute_force(Simulation& sim, const char* where) {
  sim.evaluate_forces_now();
  const auto reference = test_support::brute_force(sim);
  const auto& p = sim.particles();
  double scale = 1e-300;
  for (double f : reference.fx) scale = std::max(scale, std::abs(f));
  std::size_t touching = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    touching += reference.fx[i] != 0.0;
    EXPECT_NEAR(p.fx[i], reference.fx[i], 1e-12 * scale) << where << " particle " << i;
    EXPECT_NEAR(p.fy[i], reference.fy[i], 1e-12 * scale) << where << " particle " << i;
    if (sim.effects().friction) {
      EXPECT_NEAR(p.torque[i], reference.torque[i], 1e-12 * scale) << where << " particle " << i;
    }
  }
  EXPECT_GT(touching, 0u) << where << ": the state should have contacts";
}

struct ForceCase {
  const char* name;
  double mu;
  FrictionRule rule;
  const char* normal = "hooke";
  const char* tangential = "coulomb";
  double restitution = 1.0;
  const char* sizes = "monodisperse";
};

void PrintTo(const ForceCase& c, std::ostream* out) {
  *out << c.name << ": mu " << c.mu << ", " << c.normal << ", " << c.tangential << ", e "
       << c.restitution << ", " << c.sizes;
}

class ForcesAgainstBruteForce : public ::testing::TestWithParam<ForceCase> {};

// Random sheared states at many steps, including either side of the offset wrapping to 0:
// every law (the dashpots included), the spring with the memory its contacts have gathered,
// disks of one size and of several.
TEST_P(ForcesAgainstBruteForce, AtRandomStatesAndAcrossTheOffsetWrap) {
  Scene s;
  s.nu = 0.75;
  s.box = 12.0;
  s.mu = GetParam().mu;
  s.friction = GetParam().rule;
  s.normal = GetParam().normal;
  s.tangential = GetParam().tangential;
  s.restitution = GetParam().restitution;
  s.sizes = size_distribution_from_string(GetParam().sizes);
  s.gamma_dot = 0.05;  // fast shear: the offset wraps every 2000 steps at Δt = 0.01
  s.tau = 1e-4;
  s.seed = 5;
  Simulation sim(s);
  const std::uint64_t wrap_step = 2000;
  sim.advance(wrap_step - 2);
  for (int k = 0; k < 4; ++k) {  // steps 1998 .. 2001: Δ just below L, then just above 0
    sim.advance(1);
    expect_forces_match_brute_force(sim, "near the wrap");
  }
  EXPECT_LT(sim.offset(), 0.5);
  for (int k = 0; k < 5; ++k) {
    sim.advance(337);
    expect_forces_match_brute_force(sim, "random step");
  }
  if (s.tangential == std::string("spring") && s.mu > 0) {
    EXPECT_GT(sim.contact_history().touching().size(), 0u) << "the springs hold memory";
  }
}

INSTANTIATE_TEST_SUITE_P(
    ContactLaws, ForcesAgainstBruteForce,
    ::testing::Values(
        ForceCase{"frictionless", 0.0, FrictionRule::capped},
        ForceCase{"capped", 0.5, FrictionRule::capped}, ForceCase{"sign", 0.5, FrictionRule::sign},
        ForceCase{"capped_dashpot", 0.5, FrictionRule::capped, "hooke", "coulomb", 0.7},
        ForceCase{"hertz", 0.0, FrictionRule::capped, "hertz"},
        ForceCase{"hertz_capped_damped", 0.5, FrictionRule::capped, "hertz", "coulomb", 0.6},
        ForceCase{"spring", 0.5, FrictionRule::capped, "hooke", "spring"},
        ForceCase{"hertz_spring_damped", 0.5, FrictionRule::capped, "hertz", "spring", 0.8},
        ForceCase{"bidisperse_capped_dashpot", 0.5, FrictionRule::capped, "hooke", "coulomb", 0.7,
                  "bidisperse,ratio=1.4,fraction=0.5"},
        ForceCase{"bidisperse_hertz_spring", 0.5, FrictionRule::capped, "hertz", "spring", 0.8,
                  "bidisperse,ratio=1.4,fraction=0.5"},
        ForceCase{"uniform_sign", 0.5, FrictionRule::sign, "hooke", "coulomb", 1.0,
                  "uniform,min=0.7,max=1.3"},
        ForceCase{"lognormal_spring_dashpot", 0.3, FrictionRule::capped, "hooke", "spring", 0.5,
                  "lognormal,sigma=0.25"}),
    test_support::by_name);

// The Verlet list must hold every touching pair at every step while the images slide.
TEST(NeighbourList, HoldsEveryContactUnderLeesEdwardsDrift) {
  Scene s;
  s.nu = 0.7;
  s.box = 12.0;
  s.mu = 0.3;
  s.gamma_dot = 0.05;
  s.seed = 9;
  Simulation sim(s);
  std::uint64_t checked_contacts = 0;
  for (int step = 0; step < 4000; ++step) {
    sim.advance(1);
    const auto& list = sim.neighbour_list();
    const auto& id = sim.storage_ids();  // the list is over storage indices (cell order)
    std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
    for (std::size_t k = 0; k < list.pair_count(); ++k)
      listed.emplace(std::minmax(id[list.first()[k]], id[list.second()[k]]));
    for (const auto& pair : test_support::brute_pairs(sim, list.guard_radius())) {
      ASSERT_TRUE(listed.count(pair))
          << "pair " << pair.first << "," << pair.second << " missing at step " << sim.step_count();
      ++checked_contacts;
    }
  }
  EXPECT_GT(checked_contacts, 1000u);
  EXPECT_GT(sim.neighbour_list().builds(), 5u);
}

// A contact straddling the sheared boundary gives the same force as the same pair placed
// inside the box, with j's image position and velocity.
TEST(LeesEdwards, ContactAcrossTheShearedBoundaryEqualsTheSamePairInside) {
  Scene s;
  s.nu = 2.0 * M_PI / 100.0;  // two disks in a 10 × 10 box
  s.box = 10.0;
  s.mu = 0.4;
  s.gamma_dot = 0.03;
  s.tau = 0.0;
  Simulation across(s);
  across.advance(1234);  // a non-trivial offset
  const double delta = across.offset();
  ASSERT_GT(delta, 1.0);
  const double u = across.box().image_velocity();

  Particles p = across.particles();
  p.x = {2.0, std::fmod(2.7 - delta + 10.0, 10.0)};
  p.y = {9.5, 0.3};  // j's image sits at (2.7, 10.3)
  p.vx = {0.01, -0.02};
  p.vy = {-0.003, 0.004};
  p.omega = {0.02, -0.01};
  across.set_particles(p);

  Simulation inside(s);
  inside.advance(1234);
  Particles q = p;
  q.x = {2.0, 2.7};
  q.y = {4.5, 5.3};
  q.vx = {0.01, -0.02 + u};
  inside.set_particles(q);

  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(across.particles().fx[i], inside.particles().fx[i], 1e-14);
    EXPECT_NEAR(across.particles().fy[i], inside.particles().fy[i], 1e-14);
    EXPECT_NEAR(across.particles().torque[i], inside.particles().torque[i], 1e-14);
  }
  EXPECT_GT(std::abs(across.particles().fx[0]), 1e-3);
  EXPECT_GT(std::abs(across.particles().torque[0]), 1e-4);
}

// μ = 0 and τ̃ = 0: the step has no rotational arithmetic, so spins never change.
TEST(Effects, FrictionlessUntorquedStepLeavesSpinsUntouched) {
  Scene s;
  s.nu = 0.7;
  s.box = 15.0;
  s.mu = 0.0;
  s.tau = 0.0;
  s.gamma_dot = 0.01;
  Simulation sim(s);
  const auto spins = sim.particles().omega;
  sim.advance(3000);
  EXPECT_EQ(sim.particles().omega, spins);
  EXPECT_FALSE(sim.effects().friction);
  EXPECT_FALSE(sim.effects().torque);
  // The normal dashpot reads velocities but is no spin arithmetic either.
  s.restitution = 0.5;
  Simulation damped(s);
  const auto damped_spins = damped.particles().omega;
  damped.advance(3000);
  EXPECT_EQ(damped.particles().omega, damped_spins);
  EXPECT_TRUE(damped.effects().normal_damping);
}

}  // namespace
}  // namespace spinshear::engine
