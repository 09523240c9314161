// Steady sheared states in a small box (physics.md §6): the energy balance Φ = D and the
// angular momentum balance σ_− = −n I τ̃ / 2 hold within their error bars.
#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/engine/protocol.hpp"

namespace spinshear::engine {
namespace {

Summary steady_state(double tau_scaled, std::uint64_t seed, double restitution = 1.0) {
  Scene s;
  s.restitution = restitution;
  s.nu = 0.6;
  s.box = 20.0;
  s.mu = 0.5;
  s.gamma_dot = 2e-3;
  s.tau = tau_scaled * s.gamma_dot * s.gamma_dot;
  s.seed = seed;
  Simulation sim(s);
  Measurement measurement(sim);
  RunProtocol protocol;
  protocol.warmup_steps = steps_for(2.0, -1, s, "warmup");
  protocol.measure_steps = steps_for(8.0, -1, s, "measure");
  protocol.sample_interval = 20;
  EXPECT_TRUE(run_protocol(sim, measurement, protocol));
  return measurement.summary();
}

void expect_balances(const Summary& m, double tau_scaled) {
  using O = Observable;
  const auto& energy = m[O::energy_balance_residual];
  const auto& phi = m[O::Phi];
  const double dissipation = m[O::dissipation].mean + m[O::dissipation_normal].mean;
  ASSERT_GT(m[O::dissipation].mean, 0.0);
  // Φ − D − D_n within 3 standard errors, and small against Φ itself.
  EXPECT_LT(std::abs(energy.mean), 3.0 * energy.standard_error + 1e-3 * phi.mean)
      << "Phi " << phi.mean << " D " << m[O::dissipation].mean << " D_n "
      << m[O::dissipation_normal].mean;
  EXPECT_LT(std::abs(phi.mean - dissipation), 0.05 * phi.mean);
  // σ_− + n I τ̃ / 2 within 3 standard errors.
  const auto& spin = m[O::spin_balance_residual];
  EXPECT_LT(std::abs(spin.mean), 3.0 * spin.standard_error + 1e-9);
  if (tau_scaled != 0.0) {
    const double n = 0.6 / M_PI;  // number density at ν = 0.6 (a = 1)
    const double expected = -0.5 * n * 0.5 * tau_scaled * 4e-6;
    EXPECT_NEAR(m[O::sigma_minus].mean, expected, 0.1 * std::abs(expected));
    // A torque that drives spin against the vorticity makes R non-zero (τ̃ > 0: R < 0).
    EXPECT_LT(m[O::R].mean * tau_scaled, 0.0);
    EXPECT_GT(std::abs(m[O::R].mean), 5.0 * m[O::R].standard_error);
  }
  EXPECT_GT(m[O::sigma_plus].mean, 0.0);
  EXPECT_GT(m[O::pressure].mean, 0.0);
}

TEST(SteadyState, BalancesWithoutTorque) {
  const Summary m = steady_state(0.0, 21);
  EXPECT_EQ(m[Observable::dissipation_normal].mean, 0.0);  // e = 1: no dashpot at all
  expect_balances(m, 0.0);
}

TEST(SteadyState, BalancesWithTorque) {
  expect_balances(steady_state(5.0, 22), 5.0);
}

// Normal damping: the dashpot takes its share, Φ = D + D_n.
TEST(SteadyState, BalancesWithNormalDamping) {
  const Summary m = steady_state(0.0, 24, 0.7);
  EXPECT_GT(m[Observable::dissipation_normal].mean, 0.2 * m[Observable::dissipation].mean);
  expect_balances(m, 0.0);
}

TEST(SteadyState, BalancesWithReversedTorque) {
  expect_balances(steady_state(-5.0, 23), -5.0);
}

// Disks of two sizes, Hertz with its dashpot and the tangential spring, under torque: the
// energy balance Φ = D + D_n (the springs' energy, stored and given back, does not count in a
// steady state) and the spin balance σ_− = −(τ̃/2A) Σ I_i hold within their error bars.
TEST(SteadyState, BalancesWithSpringsHertzAndTwoSizes) {
  Scene s;
  s.nu = 0.6;
  s.box = 24.0;
  s.mu = 0.5;
  s.restitution = 0.8;
  s.normal = "hertz";
  s.tangential = "spring";
  s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  s.gamma_dot = 2e-3;
  s.tau = 5.0 * s.gamma_dot * s.gamma_dot;
  s.seed = 25;
  Simulation sim(s);
  Measurement measurement(sim);
  RunProtocol protocol;
  protocol.warmup_steps = steps_for(2.0, -1, s, "warmup");
  protocol.measure_steps = steps_for(8.0, -1, s, "measure");
  protocol.sample_interval = 20;
  ASSERT_TRUE(run_protocol(sim, measurement, protocol));
  const Summary m = measurement.summary();
  using O = Observable;
  const auto& energy = m[O::energy_balance_residual];
  const double phi = m[O::Phi].mean;
  EXPECT_LT(std::abs(energy.mean), 3.0 * energy.standard_error + 1e-3 * phi);
  EXPECT_LT(std::abs(phi - m[O::dissipation].mean - m[O::dissipation_normal].mean), 0.05 * phi);
  EXPECT_GT(m[O::dissipation_normal].mean, 0.0);
  const auto& spin = m[O::spin_balance_residual];
  EXPECT_LT(std::abs(spin.mean), 3.0 * spin.standard_error + 1e-9);
  double inertia = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) inertia += sim.particles().inertia_of(i);
  const double expected = -0.5 * inertia / sim.box().area() * s.tau;
  EXPECT_NEAR(m[O::sigma_minus].mean, expected, 0.1 * std::abs(expected));
}

}  // namespace
}  // namespace spinshear::engine
