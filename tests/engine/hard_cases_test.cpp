// The hard cases that must stay numerically stable (issue: accuracy and hard cases).
#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/engine/protocol.hpp"
#include "support/brute_force.hpp"
#include "support/test_names.hpp"

namespace spinshear::engine {
namespace {

Summary shear(Scene s, double warmup_strain, double measure_strain, std::uint64_t interval = 20) {
  Simulation sim(s);
  Measurement measurement(sim);
  RunProtocol protocol;
  protocol.warmup_steps = steps_for(warmup_strain, -1, s, "warmup");
  protocol.measure_steps = steps_for(measure_strain, -1, s, "measure");
  protocol.sample_interval = interval;
  EXPECT_TRUE(run_protocol(sim, measurement, protocol));
  return measurement.summary();
}

void expect_energy_balance(const Summary& m, double tolerance_fraction) {
  const auto& residual = m[Observable::energy_balance_residual];
  const double phi = m[Observable::Phi].mean;
  ASSERT_GT(phi, 0.0);
  EXPECT_LT(std::abs(residual.mean), 3.0 * residual.standard_error + tolerance_fraction * phi)
      << "Phi " << phi << " D " << m[Observable::dissipation].mean;
}

// Dense: ν = 0.82–0.85 starts without overlaps and shears stably. "Stably" here: no overlap
// ever beyond 0.1 a at γ̇ = 1e-3 (near jamming the overlaps are set by the pressure, not by
// single impacts: 0.074 a was seen at ν = 0.85 and 0.12 a at γ̇ = 2e-3), finite values, and
// the energy balance within its error bar.
class DenseShear : public ::testing::TestWithParam<double> {};

TEST_P(DenseShear, StartsWithoutOverlapAndShearsStably) {
  Scene s;
  s.nu = GetParam();
  s.box = 60.0;
  s.mu = 0.3;
  s.gamma_dot = 1e-3;
  s.seed = 31;
  {
    Simulation start(s);
    ASSERT_TRUE(test_support::brute_pairs(start, 2.0).empty());
  }
  const Summary m = shear(s, 0.3, 0.5);
  EXPECT_LT(m.max_overlap, 0.1);
  EXPECT_GT(m[Observable::pressure].mean, 0.0);
  EXPECT_TRUE(std::isfinite(m[Observable::T_t].mean));
  expect_energy_balance(m, 0.05);
}

INSTANTIATE_TEST_SUITE_P(AreaFractions, DenseShear, ::testing::Values(0.82, 0.85));

// Strong friction and strong torque keep both balances.
struct Strong {
  const char* name;
  double mu, tau_scaled;
};

void PrintTo(const Strong& c, std::ostream* out) {
  *out << "mu " << c.mu << ", tau_scaled " << c.tau_scaled;
}
class StrongDriving : public ::testing::TestWithParam<Strong> {};

TEST_P(StrongDriving, BalancesHold) {
  Scene s;
  s.nu = 0.6;
  s.box = 20.0;
  s.mu = GetParam().mu;
  s.gamma_dot = 2e-3;
  s.tau = GetParam().tau_scaled * s.gamma_dot * s.gamma_dot;
  s.seed = 41;
  const Summary m = shear(s, 2.0, 8.0);
  expect_energy_balance(m, 0.02);
  const auto& spin = m[Observable::spin_balance_residual];
  const double expected_sigma_minus = -0.5 * (s.realised_nu() / M_PI) * kInertia * s.tau;
  EXPECT_LT(std::abs(spin.mean), 3.0 * spin.standard_error + 0.02 * std::abs(expected_sigma_minus));
  if (GetParam().tau_scaled != 0.0) {
    const double r = m[Observable::R].mean / s.gamma_dot;
    EXPECT_GT(std::abs(r), 1.0) << "the strong-torque case must reach |r| > 1";
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, StrongDriving,
                         ::testing::Values(Strong{"mu_0_8", 0.8, 0.0}, Strong{"mu_2", 2.0, 0.0},
                                           Strong{"mu_0_8_tau_scaled_60", 0.8, 60.0},
                                           Strong{"mu_2_tau_scaled_minus60", 2.0, -60.0}),
                         test_support::by_name);

// The raw sign law chatters at ξ_t ≈ 0: friction reverses every step, so the friction power
// counted at the half steps overstates what is dissipated; the exact books (the work friction
// does in the integrator) do not. The chatter stays bounded (a stable run, D within a few Φ).
// This short window is not a steady state, so Φ − D here also holds the energy change:
// EnergyBooks tests the balance with it.
TEST(SignFriction, ChatterIsBoundedAndMeasuredAgainstTheCappedRule) {
  Scene s;
  s.nu = 0.7;
  s.box = 20.0;
  s.mu = 2.0;
  s.gamma_dot = 5e-3;
  s.seed = 51;
  s.friction = FrictionRule::capped;
  const Summary capped = shear(s, 1.0, 4.0);
  s.friction = FrictionRule::sign;
  const Summary sign = shear(s, 1.0, 4.0);
  EXPECT_GT(sign[Observable::dissipation_halfstep].mean, 1.3 * sign[Observable::dissipation].mean)
      << "the sign law's chatter should show in the half-step estimate";
  EXPECT_LT(capped[Observable::dissipation_halfstep].mean,
            1.5 * capped[Observable::dissipation].mean);
  EXPECT_LT(sign[Observable::dissipation].mean, 3.0 * sign[Observable::Phi].mean)
      << "chatter must stay bounded";
  EXPECT_TRUE(std::isfinite(sign[Observable::T_r].mean));
  EXPECT_LT(sign.max_overlap, 0.2);
}

// A time step far beyond the contact's resolution: the run stops with a clear message
// instead of producing garbage.
TEST(Instability, IsDetectedAndExplained) {
  Scene s;
  s.nu = 0.8;
  s.box = 20.0;
  s.mu = 0.3;
  s.gamma_dot = 0.1;
  s.dt = 0.19;
  Simulation sim(s);
  Measurement measurement(sim);
  RunProtocol protocol;
  protocol.warmup_steps = 2000;
  protocol.measure_steps = 2000;
  protocol.sample_interval = 10;
  try {
    run_protocol(sim, measurement, protocol);
    FAIL() << "expected the run to be reported unstable";
  } catch (const InstabilityError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("unstable"), std::string::npos) << message;
    EXPECT_NE(message.find("smaller dt"), std::string::npos) << message;
  }
  EXPECT_EQ(measurement.samples(), 0u) << "no sample of an unstable state is kept";
}

// A pair in contact across the sheared boundary while the offset wraps from L to 0.
TEST(LeesEdwards, ContactAcrossTheBoundaryWhileTheOffsetWraps) {
  Scene s;
  s.nu = 2.0 * M_PI / 100.0;
  s.box = 10.0;
  s.mu = 0.5;
  s.gamma_dot = 0.1;  // wraps every 1000 steps
  Simulation sim(s);
  sim.advance(995);
  Particles p = sim.particles();
  const double delta = sim.offset();
  // i near the top, j's image just above it, slowly approaching.
  p.x = {5.0, std::fmod(5.0 - delta + 20.0, 10.0)};
  p.y = {9.2, 0.75};
  p.vx = {0.0, -sim.box().image_velocity()};  // j's image at rest relative to i
  p.vy = {0.0, 0.0};
  p.omega = {0.0, 0.0};
  sim.set_particles(p);
  double momentum_x = sim.momentum()[0];
  for (int k = 0; k < 10; ++k) {
    sim.advance(1);  // crosses step 1000, where Δ goes from ≈ L to ≈ 0
    const auto reference = test_support::brute_force(sim);
    sim.evaluate_forces_now();
    EXPECT_GT(std::abs(sim.particles().fy[0]), 0.1)
        << "still touching at step " << sim.step_count();
    EXPECT_NEAR(sim.particles().fy[0], reference.fy[0], 1e-13);
    EXPECT_NEAR(sim.particles().fx[0], reference.fx[0], 1e-13);
  }
  EXPECT_LT(sim.offset(), 0.1);
  // Momentum changes only by the image velocity jumps of particles that re-enter.
  EXPECT_NEAR(sim.momentum()[0], momentum_x, 1e-12);
}

// Long runs: strain, time and offset derive from the integer step; after 1e7 steps the offset
// equals the closed form (γ̇ L t) mod L.
TEST(LongRun, OffsetAfterTenMillionStepsEqualsTheClosedForm) {
  Scene s;
  s.nu = 2.0 * M_PI / 64.0;  // two disks in an 8 a box: 1e7 steps in about a second
  s.box = 8.0;
  s.mu = 0.3;
  s.gamma_dot = 1.3e-3;
  s.dt = 0.01;
  Simulation sim(s);
  sim.advance(10'000'000);
  ASSERT_EQ(sim.step_count(), 10'000'000u);
  const double t = 10'000'000 * 0.01;
  // Compare on the circle: Δ = L − ε and Δ = 0 are the same offset.
  const double closed_form = std::fmod(1.3e-3 * 8.0 * t, 8.0);
  const double difference = std::abs(sim.offset() - closed_form);
  EXPECT_LT(std::min(difference, 8.0 - difference), 1e-10) << sim.offset() << " vs " << closed_form;
  EXPECT_NEAR(sim.box().strain(sim.step_count()), 1.3e-3 * t, 1e-12);
  for (double x : sim.particles().x) {
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 8.0);
  }
}

// Two disks far apart in a sheared box; the first is given (x, y, v).
Simulation lone_disks(double x, double y, double vx, double vy) {
  Scene s;
  s.box = 20.0;
  s.nu = 2.0 * M_PI / 400.0;
  s.mu = 0.3;
  s.gamma_dot = 0.05;
  s.dt = 0.01;
  Simulation sim(s);
  sim.advance(777);  // a non-trivial offset Δ
  Particles p = sim.particles();
  p.x = {x, 15.0};
  p.y = {y, 10.0};
  p.vx = {vx, 0.0};
  p.vy = {vy, 0.0};
  p.omega = {0.0, 0.0};
  sim.set_particles(p);
  return sim;
}

// physics.md §3: a disk whose y lands in (−ulp(L)/2, 0) rounds to y + L = L. It has not
// crossed to the top: it stays at the bottom edge, y = 0, without the top edge's shift.
TEST(LeesEdwards, ReentryJustBelowYZeroKeepsTheDiskAtTheBottomWithoutTheShift) {
  const double ulp = std::nextafter(20.0, 30.0) - 20.0;
  const double y0 = 0.25 * ulp, vy = -0.5 * ulp / 0.01;  // y after the drift: −ulp/4
  Simulation sim = lone_disks(5.0, y0, 0.003, vy);
  ASSERT_GT(sim.offset(), 1.0);
  const double x_after = 5.0 + 0.003 * 0.01;
  sim.advance(1);
  const Particles& p = sim.particles();
  EXPECT_EQ(p.y[0], 0.0);
  EXPECT_EQ(p.x[0], x_after);  // no x + Δ
  EXPECT_EQ(p.vx[0], 0.003);   // no c_x + γ̇L
  // A disk that really crosses y = 0 re-enters at the top with the shift.
  Simulation crossing = lone_disks(5.0, 0.001, 0.003, -0.2);
  const double delta = crossing.box().offset(crossing.step_count() + 1);
  crossing.advance(1);
  EXPECT_NEAR(crossing.particles().y[0], 20.0 - 0.001, 1e-12);
  EXPECT_NEAR(crossing.particles().x[0], x_after + delta, 1e-12);
  EXPECT_NEAR(crossing.particles().vx[0], 0.003 + 0.05 * 20.0, 1e-12);
}

// A non-finite velocity stops the run at the step whose drift it enters, with the named
// instability error, before it reaches the neighbour list.
TEST(Instability, NonFiniteVelocityStopsTheRunAtTheStepItAppears) {
  for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    Simulation sim = lone_disks(5.0, 5.0, 0.0, 0.0);
    const std::uint64_t start = sim.step_count();
    Particles p = sim.particles();
    p.vy[1] = bad;
    sim.set_particles(p);
    try {
      sim.advance(100);
      FAIL() << "expected an InstabilityError for a velocity " << bad;
    } catch (const InstabilityError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("at step " + std::to_string(start + 1) + ":"), std::string::npos)
          << message;
      EXPECT_NE(message.find("non-finite"), std::string::npos) << message;
      EXPECT_NE(message.find("smaller dt"), std::string::npos) << message;
    }
    EXPECT_EQ(sim.step_count(), start);
  }
}

}  // namespace
}  // namespace spinshear::engine
