// μ = 0, τ̃ = 0, γ̇ = 0: the dynamics is Hamiltonian. Velocity Verlet keeps the energy error
// bounded and O(Δt²), and conserves momentum to rounding.
#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine {
namespace {

Scene elastic_gas(double dt, std::uint64_t seed = 3) {
  Scene s;
  s.nu = 0.5;
  s.box = 16.0;
  s.mu = 0.0;
  s.tau = 0.0;
  s.gamma_dot = 0.0;
  s.dt = dt;
  s.velocity_noise = 0.05;
  s.seed = seed;
  return s;
}

// Each collision of a C¹ (Hooke) contact leaves an O(Δt²) energy error whose sign depends on
// the phase of the contact onset, so in a gas the error random-walks with an O(Δt²) size.
// The rms of (E(t) − E(0))/E(0) over time, averaged over 16 seeds, measures that size.
double rms_energy_error(double dt) {
  double sum = 0.0;
  const int seeds = 16;
  for (int seed = 1; seed <= seeds; ++seed) {
    Simulation sim(elastic_gas(dt, static_cast<std::uint64_t>(seed)));
    const double e0 = sim.kinetic_energy() + sim.potential_energy();
    const auto steps = static_cast<std::uint64_t>(std::llround(200.0 / dt));
    double squares = 0.0;
    std::uint64_t samples = 0;
    for (std::uint64_t k = 0; k < steps; k += 10) {
      sim.advance(10);
      const double error = (sim.kinetic_energy() + sim.potential_energy() - e0) / e0;
      squares += error * error;
      ++samples;
    }
    sum += squares / static_cast<double>(samples);
  }
  return std::sqrt(sum / seeds);
}

TEST(Conservation, EnergyErrorBoundedAndShrinkingAsDtSquared) {
  const double e1 = rms_energy_error(0.04);
  const double e2 = rms_energy_error(0.02);
  const double e3 = rms_energy_error(0.01);
  EXPECT_LT(e1, 1e-3);
  EXPECT_GT(e3, 0.0);
  // Halving Δt divides the error by about 4; measured here 4.8 and 4.0 — the window allows
  // the seed-to-seed noise of a random walk, and rejects O(Δt) (2) and O(Δt³) (8).
  EXPECT_GT(e1 / e2, 3.0) << e1 << " " << e2;
  EXPECT_LT(e1 / e2, 6.5) << e1 << " " << e2;
  EXPECT_GT(e2 / e3, 3.0) << e2 << " " << e3;
  EXPECT_LT(e2 / e3, 6.5) << e2 << " " << e3;
}

TEST(Conservation, MomentumConservedToRounding) {
  Simulation sim(elastic_gas(0.01));
  const auto p0 = sim.momentum();
  double scale = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) scale += std::abs(sim.particles().vx[i]);
  sim.advance(20000);
  const auto p1 = sim.momentum();
  EXPECT_NEAR(p1[0], p0[0], 1e-12 * scale);
  EXPECT_NEAR(p1[1], p0[1], 1e-12 * scale);
}

TEST(Conservation, FrictionOnlyRemovesEnergy) {
  // μ > 0, no shear or torque: the energy never rises beyond the O(Δt²) integrator error.
  Scene s = elastic_gas(0.01);
  s.mu = 0.5;
  Simulation sim(s);
  double previous = sim.kinetic_energy() + sim.potential_energy();
  const double e0 = previous;
  for (int k = 0; k < 100; ++k) {
    sim.advance(400);
    const double e = sim.kinetic_energy() + sim.potential_energy();
    EXPECT_LT(e, previous + 1e-4 * e0);
    previous = e;
  }
  EXPECT_LT(previous, 0.9 * e0);
}

}  // namespace
}  // namespace spinshear::engine
