// Exact energy books (physics.md §6): D is the work friction does in the integrator, so the
// energy lost equals ∫ D dt in a binary collision, and Φ − D − D_n equals the rate of change of
// the peculiar energy in a sheared window, to the integrator's energy error; the half-step
// estimate (1/A) Σ |f| |ξ_t(n+½)| is biased, grossly so for the chattering sign law.
#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/engine/measurement.hpp"

namespace spinshear::engine {
namespace {

// Peculiar kinetic energy (translational about the affine profile, and rotational) plus the
// elastic energy of the overlaps.
double peculiar_energy(const Simulation& sim) {
  const Particles& p = sim.particles();
  const double half_length = 0.5 * sim.box().length(), gamma_dot = sim.box().gamma_dot();
  double energy = sim.potential_energy();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double cx = p.vx[i] - gamma_dot * (p.y[i] - half_length);
    energy +=
        0.5 * kMass * (cx * cx + p.vy[i] * p.vy[i]) + 0.5 * kInertia * p.omega[i] * p.omega[i];
  }
  return energy;
}

TEST(EnergyBooks, BinaryCollisionLosesExactlyTheFrictionWork) {
  for (double theta : {0.2, 0.7, 1.2}) {  // sticking and sliding branches at μ = 0.3
    Scene s;
    s.box = 20.0;
    s.nu = 2.0 * M_PI / 400.0;
    s.mu = 0.3;
    s.gamma_dot = 0.0;
    s.dt = 0.005;
    Simulation sim(s);
    Particles p = sim.particles();
    const double speed = 0.01, gap = 0.05;
    p.x = {10.0, 12.0 + gap};
    p.y = {10.0, 10.0 - std::tan(theta) * gap};
    p.vx = {0.0, -speed * std::cos(theta)};
    p.vy = {0.0, speed * std::sin(theta)};
    p.omega = {0.0, 0.0};
    sim.set_particles(p);
    const double before = peculiar_energy(sim);
    double exact = 0.0, halfstep = 0.0;
    for (int k = 0; k < 4000; ++k) {
      const Sample sample = take_sample(sim, sim.advance_measured());
      exact += sample[Observable::dissipation] * s.dt * sim.box().area();
      halfstep += sample[Observable::dissipation_halfstep] * s.dt * sim.box().area();
    }
    const double lost = before - peculiar_energy(sim);
    ASSERT_GT(lost, 1e-8);
    EXPECT_NEAR(exact / lost, 1.0, 1e-4) << "theta " << theta;
    EXPECT_GT(std::abs(halfstep / lost - 1.0), 1e-3) << "theta " << theta;  // the bias it had
  }
}

struct WindowBooks {
  double phi = 0, dissipation = 0, dissipation_normal = 0, halfstep = 0, energy_rate = 0;
};

// A sheared window measured at every step; not a steady state, so the energy change counts.
WindowBooks sheared_window(FrictionRule rule, double restitution, double dt) {
  Scene s;
  s.nu = 0.7;
  s.box = 20.0;
  s.mu = 2.0;
  s.gamma_dot = 5e-3;
  s.seed = 51;
  s.dt = dt;
  s.friction = rule;
  s.restitution = restitution;
  Simulation sim(s);
  sim.advance(static_cast<std::uint64_t>(0.5 / (s.gamma_dot * dt)));
  const double before = peculiar_energy(sim);
  const auto steps = static_cast<std::uint64_t>(1.0 / (s.gamma_dot * dt));
  WindowBooks b;
  for (std::uint64_t k = 0; k < steps; ++k) {
    const Sample sample = take_sample(sim, sim.advance_measured());
    b.phi += sample[Observable::Phi];
    b.dissipation += sample[Observable::dissipation];
    b.dissipation_normal += sample[Observable::dissipation_normal];
    b.halfstep += sample[Observable::dissipation_halfstep];
  }
  const double n = static_cast<double>(steps);
  b.phi /= n;
  b.dissipation /= n;
  b.dissipation_normal /= n;
  b.halfstep /= n;
  b.energy_rate = (peculiar_energy(sim) - before) / (sim.box().area() * n * dt);
  return b;
}

TEST(EnergyBooks, ShearedWindowBalancesToTheIntegratorError) {
  for (auto [rule, e] : {std::pair{FrictionRule::capped, 1.0}, std::pair{FrictionRule::sign, 1.0},
                         std::pair{FrictionRule::capped, 0.7}}) {
    const WindowBooks b = sheared_window(rule, e, 0.01);
    const double residual = b.phi - b.dissipation - b.dissipation_normal - b.energy_rate;
    // Elastic normal law: 1 % (measured 0.1 %); with the dashpot, whose force follows the
    // half-step velocity, the integrator's energy error is larger: 3 % (measured 1.8 %).
    EXPECT_LT(std::abs(residual), (e < 1.0 ? 0.03 : 0.01) * b.phi)
        << to_string(rule) << " e " << e << ": Phi " << b.phi << " D " << b.dissipation << " D_n "
        << b.dissipation_normal << " dE/dt " << b.energy_rate;
    if (e < 1.0) {
      EXPECT_GT(b.dissipation_normal, 0.05 * b.dissipation);
    }
    // The sign law chatters at ξ_t ≈ 0: the half-step estimate counts that twice and more.
    if (rule == FrictionRule::sign) {
      EXPECT_GT(b.halfstep, 1.3 * b.dissipation);
    }
  }
}

}  // namespace
}  // namespace spinshear::engine
