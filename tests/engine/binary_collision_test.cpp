// Exact binary-collision results (physics.md §2, §8): e = 1 head-on, the Walton–Braun
// sliding branch β = −1 + (1 + 1/K) μ (1 + e) cot ϑ, and β ≈ 0 on the sticking branch.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "spinshear/engine/simulation.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;

// Two disks in a 20 × 20 box without shear: i at rest at the centre, j arriving with
// speed v at impact angle ϑ (tan ϑ = |ξ_t| / ξ_n), no spins.
CollisionRecord collide(double mu, double theta, FrictionRule rule, double speed = 0.01,
                        double dt = 0.005, double restitution = 1.0) {
  Scene s;
  s.restitution = restitution;
  s.box = 20.0;
  s.nu = 2.0 * M_PI / 400.0;
  s.mu = mu;
  s.gamma_dot = 0.0;
  s.dt = dt;
  s.friction = rule;
  Simulation sim(s);
  Particles p = sim.particles();
  // Relative velocity of i w.r.t. j is speed along −(cos ϑ k + sin ϑ t)… choose k = x̂ at
  // contact: j starts to the right of i, moves left with a tangential component.
  const double gap = 0.05;
  p.x = {10.0, 10.0 + 2.0 + gap};
  p.y = {10.0, 10.0};
  p.vx = {0.0, -speed * std::cos(theta)};
  p.vy = {0.0, speed * std::sin(theta)};
  p.omega = {0.0, 0.0};
  // Offset j so that it reaches contact with the normal along x̂.
  const double time_to_contact = gap / (speed * std::cos(theta));
  p.y[1] -= speed * std::sin(theta) * time_to_contact;
  sim.set_particles(p);
  Recorder recorder;
  sim.start_tracking(&recorder);
  const auto limit = static_cast<std::uint64_t>(4.0 * time_to_contact / dt + 20.0 / dt);
  for (std::uint64_t k = 0; k < limit && recorder.records.empty(); ++k) sim.advance(1);
  sim.stop_tracking();
  EXPECT_EQ(recorder.records.size(), 1u);
  return recorder.records.empty() ? CollisionRecord{} : recorder.records.front();
}

double roughness(const CollisionRecord& r) {
  return -r.post.xi_t / r.pre.xi_t;
}

TEST(BinaryCollision, HeadOnFrictionlessIsElastic) {
  const CollisionRecord r = collide(0.0, 0.0, FrictionRule::capped);
  ASSERT_TRUE(r.complete);
  EXPECT_GT(r.pre.xi_n, 0.0);
  // e = −ξ̌_n / ξ_n: velocity Verlet with a linear spring conserves it to O(Δt²).
  EXPECT_NEAR(-r.post.xi_n / r.pre.xi_n, 1.0, 1e-4);
  EXPECT_NEAR(r.pre.xi_t, 0.0, 1e-15);
  EXPECT_NEAR(r.post.xi_t, 0.0, 1e-15);
  EXPECT_EQ(r.interference, 0u);
  // Contact time of a linear spring: π sqrt(m_eff / κ) with m_eff = m/2.
  const double duration = static_cast<double>(r.last_step - r.first_step + 1) * 0.005;
  EXPECT_NEAR(duration, M_PI / std::sqrt(2.0), 0.011);
  // Maximum overlap v sqrt(m_eff / κ).
  EXPECT_NEAR(r.max_overlap, 0.01 / std::sqrt(2.0), 2e-6);
}

// A linear dashpot chosen from e (docs/engine.md) gives the analytic e of the damped
// oscillator that ends at l = 0, to O(Δt) from the half-step velocities of the dashpot.
TEST(BinaryCollision, HeadOnDampedGivesItsRestitution) {
  for (double e : {0.95, 0.8, 0.5, 0.2}) {
    for (double dt : {0.005, 0.0025}) {
      const CollisionRecord r = collide(0.0, 0.0, FrictionRule::capped, 0.01, dt, e);
      ASSERT_TRUE(r.complete);
      EXPECT_NEAR(-r.post.xi_n / r.pre.xi_n, e, 0.4 * dt) << "e " << e << " dt " << dt;
    }
  }
  // Contact time π / √(κ/m_eff − (γ_n / 2m_eff)²) of the damped oscillator.
  const double e = 0.5, log_e = std::log(e);
  const double zeta = -log_e / std::sqrt(M_PI * M_PI + log_e * log_e);
  const CollisionRecord r = collide(0.0, 0.0, FrictionRule::capped, 0.01, 0.0025, e);
  const double duration = static_cast<double>(r.last_step - r.first_step + 1) * 0.0025;
  EXPECT_NEAR(duration, M_PI / (std::sqrt(2.0) * std::sqrt(1.0 - zeta * zeta)), 0.006);
}

// With friction the Walton–Braun sliding branch carries (1 + e): β = −1 + 3 μ (1 + e) cot ϑ.
TEST(BinaryCollision, DampedSlidingBranchFollowsWaltonBraun) {
  const double mu = 0.1, e = 0.7;
  for (double theta : {1.0, 1.3}) {
    const CollisionRecord r = collide(mu, theta, FrictionRule::capped, 0.01, 0.0025, e);
    ASSERT_TRUE(r.complete);
    const double measured_theta = std::atan(std::abs(r.pre.xi_t) / r.pre.xi_n);
    EXPECT_NEAR(roughness(r), -1.0 + 3.0 * mu * (1.0 + e) / std::tan(measured_theta), 0.02);
    EXPECT_NEAR(-r.post.xi_n / r.pre.xi_n, e, 0.02);
  }
}

// ϑ0 where the sliding branch meets β0 = 0: tan ϑ0 = (1 + 1/K) μ (1 + e) = 6 μ.
double walton_braun(double mu, double theta) {
  return -1.0 + 6.0 * mu / std::tan(theta);
}

// The tolerance: during the contact (t_c = π/√2) the normal turns by about
// v sin ϑ t_c / (2a) ≈ 0.011 rad at v = 0.01, which shifts ξ̌_t along ť by O(ϑ-turn × ξ),
// i.e. ~1e-2 in β; Δt adds O(Δt²) ≪ that. We allow 0.02.
TEST(BinaryCollision, SlidingBranchFollowsWaltonBraun) {
  for (double mu : {0.1, 0.3}) {
    const double theta0 = std::atan(6.0 * mu);
    for (double theta : {theta0 + 0.15, 0.5 * (theta0 + M_PI / 2), M_PI / 2 - 0.12}) {
      const CollisionRecord r = collide(mu, theta, FrictionRule::capped);
      ASSERT_TRUE(r.complete);
      // The pre state is seen at the first overlapping step, a fraction of a step in.
      const double measured_theta = std::atan(std::abs(r.pre.xi_t) / r.pre.xi_n);
      EXPECT_NEAR(measured_theta, theta, 1e-4);
      EXPECT_NEAR(roughness(r), walton_braun(mu, measured_theta), 0.02)
          << "mu " << mu << " theta " << theta;
    }
  }
}

TEST(BinaryCollision, StickingBranchGivesZeroRoughness) {
  for (double mu : {0.3, 0.8}) {
    const double theta0 = std::atan(6.0 * mu);
    for (double theta : {0.3 * theta0, 0.7 * theta0}) {
      const CollisionRecord r = collide(mu, theta, FrictionRule::capped);
      ASSERT_TRUE(r.complete);
      EXPECT_NEAR(roughness(r), 0.0, 0.02) << "mu " << mu << " theta " << theta;
    }
  }
}

TEST(BinaryCollision, EnergyIsLostOnlyToFriction) {
  // μ = 0 at an oblique angle: smooth disks keep ξ_t (β = −1) and e = 1.
  const CollisionRecord r = collide(0.0, 0.7, FrictionRule::capped);
  EXPECT_NEAR(roughness(r), -1.0, 0.02);
  EXPECT_NEAR(-r.post.xi_n / r.pre.xi_n, 1.0, 0.02);
}

}  // namespace
}  // namespace spinshear::engine
