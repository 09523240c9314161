// Exact energy books (physics.md §6): D is the work friction does in the integrator, so the
// energy lost equals ∫ D dt in a binary collision, and Φ − D − D_n equals the rate of change of
// the peculiar energy in a sheared window, to the integrator's energy error; the half-step
// estimate (1/A) Σ |f| |ξ_t(n+½)| is biased, grossly so for the chattering sign law.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "spinshear/engine/measurement.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

// Peculiar kinetic energy (translational about the affine profile, and rotational) plus the
// elastic energy of the contacts (normal and tangential springs).
double peculiar_energy(const Simulation& sim) {
  const Particles& p = sim.particles();
  const double half_length = 0.5 * sim.box().length(), gamma_dot = sim.box().gamma_dot();
  double energy = sim.potential_energy();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double cx = p.vx[i] - gamma_dot * (p.y[i] - half_length);
    energy += 0.5 * p.mass_of(i) * (cx * cx + p.vy[i] * p.vy[i]) +
              0.5 * p.inertia_of(i) * p.omega[i] * p.omega[i];
  }
  return energy;
}

TEST(EnergyBooks, BinaryCollisionLosesExactlyTheFrictionWork) {
  for (const char* tangential : {"coulomb", "spring"})
    for (double theta : {0.2, 0.7, 1.2}) {  // sticking and sliding branches at μ = 0.3
      Scene s;
      s.tangential = tangential;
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
      // The energy lost is the work friction did, to the integrator's error of the normal spring
      // (a sticking spring gives most of the energy back: compared with the collision's energy).
      if (s.tangential == std::string("coulomb")) {
        EXPECT_NEAR(exact / lost, 1.0, 1e-4) << "theta " << theta;
      }
      EXPECT_NEAR(exact, lost, 1e-5 * before) << tangential << " theta " << theta;
      if (s.tangential == std::string("coulomb")) {
        EXPECT_GT(std::abs(halfstep / lost - 1.0), 1e-3) << "theta " << theta;  // the bias it had
      }
    }
}

struct WindowBooks {
  double phi = 0, dissipation = 0, dissipation_normal = 0, halfstep = 0, energy_rate = 0;
};

// A sheared window measured at every step; not a steady state, so the energy change counts.
WindowBooks sheared_window(FrictionRule rule, double restitution, double dt,
                           const char* normal = "hooke", const char* tangential = "coulomb",
                           const char* sizes = "monodisperse") {
  Scene s;
  s.normal = normal;
  s.tangential = tangential;
  s.sizes = size_distribution_from_string(sizes);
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

// With the tangential spring D is the work friction takes less what the springs store, so
// Φ − D − D_n is the change of the energy that includes the springs'; also for Hertz and two
// sizes.
TEST(EnergyBooks, ShearedWindowWithSpringsBalancesToTheIntegratorError) {
  for (const char* normal : {"hooke", "hertz"}) {
    const WindowBooks b = sheared_window(FrictionRule::capped, 0.8, 0.01, normal, "spring",
                                         "bidisperse,ratio=1.4,fraction=0.5");
    const double residual = b.phi - b.dissipation - b.dissipation_normal - b.energy_rate;
    EXPECT_LT(std::abs(residual), 0.03 * b.phi)
        << normal << ": Phi " << b.phi << " D " << b.dissipation << " D_n " << b.dissipation_normal
        << " dE/dt " << b.energy_rate;
    EXPECT_GT(b.dissipation, 0.1 * b.phi);
  }
}

// Each collision's own books (physics.md §12): the work of its friction and dashpot over its
// steps. From a start with no disk touching another (the placement), they add up to the
// engine's D and D_n over every step of the window (to rounding), for the memoryless law and
// for the spring; the collisions still open at the end are handed over with their books so
// far, and the energy their springs hold then is the part of their work that D has not yet
// counted as dissipated.
TEST(EnergyBooks, EachCollisionsBooksAddUpToTheEnginesOverTheWindow) {
  for (const auto& [tangential, restitution] :
       {std::pair{"coulomb", 0.8}, std::pair{"spring", 0.8}, std::pair{"spring", 1.0}}) {
    Scene s;
    s.nu = 0.3;
    s.box = 30.0;
    s.mu = 0.5;
    s.restitution = restitution;
    s.tangential = tangential;
    s.gamma_dot = 0.05;
    s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
    s.seed = 61;
    Simulation sim(s);
    ASSERT_EQ(sim.last_contact_sums().contacts, 0u);  // placed without overlaps
    test_support::Recorder recorder;
    sim.start_tracking(&recorder);
    double friction = 0.0, normal = 0.0;
    const double scale = sim.box().area() * s.dt;
    for (int k = 0; k < 8000; ++k) {
      const Sample sample = take_sample(sim, sim.advance_measured());
      friction += sample[Observable::dissipation] * scale;
      normal += sample[Observable::dissipation_normal] * scale;
    }
    sim.stop_tracking();
    double record_friction = 0.0, record_normal = 0.0, ended_springs = 0.0, open_springs = 0.0;
    std::size_t open = 0;
    for (const CollisionRecord& r : recorder.records) {
      record_friction += r.friction_work;
      record_normal += r.normal_work;
      (r.complete ? ended_springs : open_springs) += r.spring_energy;
      open += !r.complete;
    }
    ASSERT_GT(recorder.records.size(), 50u);
    EXPECT_GT(open, 0u);
    EXPECT_GT(friction, 0.0);
    EXPECT_NEAR((record_friction - open_springs) / friction, 1.0, 1e-10)
        << tangential << " e " << restitution;
    if (restitution < 1.0) {
      EXPECT_NEAR(record_normal / normal, 1.0, 1e-10) << tangential << " e " << restitution;
    } else {
      EXPECT_EQ(record_normal, 0.0);
      EXPECT_EQ(normal, 0.0);
    }
    // An elastic contact ends with its spring still stretched (a damped one with the load, and
    // so the spring, gone to zero): that energy is lost with the contact, and counted in D.
    if (s.tangential == std::string("spring")) {
      EXPECT_GT(open_springs, 0.0);
      if (restitution == 1.0) {
        EXPECT_GT(ended_springs, 1e-6 * record_friction);
      }
    } else {
      EXPECT_EQ(ended_springs + open_springs, 0.0);
    }
  }
}

// A sink that keeps no energy books (CollisionSink::energy_books) costs the engine neither the
// force loop's notes nor the pass after the last kick, and changes nothing else: the same
// collisions with every other field equal to the bit, NaN in place of the two works, and the
// same disks to the bit after the window, on one thread and on the threaded path.
TEST(EnergyBooks, ASinkWithoutThemGetsTheSameCollisionsAndTheSameDynamics) {
  struct WithoutBooks : test_support::Recorder {
    bool energy_books() const override { return false; }
  };
  for (const char* tangential : {"coulomb", "spring"})
    for (unsigned threads : {1u, 2u}) {
      SCOPED_TRACE(std::string(tangential) + ", threads " + std::to_string(threads));
      Scene s;
      s.nu = 0.5;
      s.box = 24.0;
      s.mu = 0.5;
      s.restitution = 0.8;
      s.tangential = tangential;
      s.gamma_dot = 0.05;
      s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
      s.seed = 7;
      NumericalOptions options;
      options.threads = threads;
      options.particles_per_thread = 1;  // the threaded path even in this small box
      Simulation booked(s, options), unbooked(s, options);
      test_support::Recorder with;
      WithoutBooks without;
      booked.start_tracking(&with);
      unbooked.start_tracking(&without);
      for (int k = 0; k < 3000; ++k) {
        booked.advance_measured();
        unbooked.advance_measured();
      }
      booked.stop_tracking();
      unbooked.stop_tracking();
      ASSERT_GT(with.records.size(), 100u);
      ASSERT_EQ(with.records.size(), without.records.size());
      double work = 0.0;
      for (std::size_t k = 0; k < with.records.size(); ++k) {
        CollisionRecord a = with.records[k], b = without.records[k];
        EXPECT_TRUE(std::isnan(b.friction_work) && std::isnan(b.normal_work)) << k;
        work += a.friction_work + a.normal_work;
        a.friction_work = a.normal_work = b.friction_work = b.normal_work = 0.0;
        ASSERT_TRUE(test_support::same_bits(&a, &b, sizeof a)) << "collision " << k;
      }
      EXPECT_GT(work, 0.0);
      const Particles &p = booked.particles(), &q = unbooked.particles();
      EXPECT_TRUE(test_support::same_bits(p.x, q.x) && test_support::same_bits(p.vx, q.vx) &&
                  test_support::same_bits(p.omega, q.omega));
    }
}

}  // namespace
}  // namespace spinshear::engine
