// The laws of physics.md §12 in binary collisions with analytic answers: Hertz's head-on e,
// contact time and deepest overlap, the Hooke dashpot's e for disks of two sizes, and the
// tangential spring's rebound (static friction) against the memoryless Coulomb law; the
// declared parameters and the effect set of each law.
#include "spinshear/engine/contact_laws.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "spinshear/engine/simulation.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;

struct Collision {
  CollisionRecord record;
  double ri = 1.0, rj = 1.0;
};

// Two disks in a 20 × 20 box without shear: i at rest, j arriving with speed v at impact
// angle ϑ, no spins. `sizes` bidisperse gives one disk of each size.
Collision collide(const Scene& base, double theta, double speed = 0.01) {
  Scene s = base;
  s.box = 20.0;
  s.nu = 2.0 * M_PI * s.sizes.mean_square_radius() / 400.0;
  s.gamma_dot = 0.0;
  Simulation sim(s);
  Particles p = sim.particles();
  Collision c;
  c.ri = p.radius_of(0);
  c.rj = p.radius_of(1);
  const double gap = 0.05;
  p.x = {8.0, 8.0 + c.ri + c.rj + gap};
  p.y = {10.0, 10.0};
  p.vx = {0.0, -speed * std::cos(theta)};
  p.vy = {0.0, speed * std::sin(theta)};
  p.omega = {0.0, 0.0};
  const double time_to_contact = gap / (speed * std::cos(theta));
  p.y[1] -= speed * std::sin(theta) * time_to_contact;
  sim.set_particles(p);
  Recorder recorder;
  sim.start_tracking(&recorder);
  const auto limit = static_cast<std::uint64_t>((4.0 * time_to_contact + 60.0) / s.dt);
  for (std::uint64_t k = 0; k < limit && recorder.records.empty(); ++k) sim.advance(1);
  sim.stop_tracking();
  EXPECT_EQ(recorder.records.size(), 1u);
  if (!recorder.records.empty()) c.record = recorder.records.front();
  return c;
}

double restitution_of(const CollisionRecord& r) {
  return -r.post.xi_n / r.pre.xi_n;
}
double roughness(const CollisionRecord& r) {
  return -r.post.xi_t / r.pre.xi_t;
}

Scene frictionless(const char* normal, double e, double dt) {
  Scene s;
  s.normal = normal;
  s.mu = 0.0;
  s.restitution = e;
  s.dt = dt;
  return s;
}

TEST(HertzLaw, DampingCoefficientGivesItsRestitution) {
  EXPECT_EQ(hertz_damping_coefficient(1.0), 0.0);
  EXPECT_NEAR(hertz_restitution(0.0), 1.0, 1e-9);
  for (double e : {0.95, 0.8, 0.5, 0.2, 0.05}) {
    const double alpha = hertz_damping_coefficient(e);
    EXPECT_GT(alpha, 0.0);
    EXPECT_NEAR(hertz_restitution(alpha), e, 1e-9) << "e " << e;
  }
}

// Elastic Hertz, F = k_n √R l^{3/2}: the deepest overlap is (5 m v² / (4 k_n √R))^{2/5} and
// the contact time 3.2187 (m² / (k_n² R v))^{1/5} (the dimensionless collision integrates to
// τ_c = 3.2187 in units of its own time scale), for disks of one size and of two.
TEST(HertzLaw, HeadOnElasticCollisionHasHertzsOverlapAndDuration) {
  for (const char* sizes : {"monodisperse", "bidisperse,ratio=1.4,fraction=0.5"}) {
    Scene s = frictionless("hertz", 1.0, 0.005);
    s.sizes = size_distribution_from_string(sizes);
    const double v = 0.02;
    const Collision c = collide(s, 0.0, v);
    const double mi = c.ri * c.ri, mj = c.rj * c.rj;
    const double m = mi * mj / (mi + mj), radius = c.ri * c.rj / (c.ri + c.rj);
    const double k = std::sqrt(radius);  // k_n √R with k_n = 1
    EXPECT_NEAR(restitution_of(c.record), 1.0, 1e-4) << sizes;
    EXPECT_NEAR(c.record.max_overlap, std::pow(5.0 * m * v * v / (4.0 * k), 0.4),
                2e-4 * c.record.max_overlap)
        << sizes;
    const double duration =
        static_cast<double>(c.record.last_step - c.record.first_step + 1) * s.dt;
    EXPECT_NEAR(duration, 3.2187 * std::pow(m * m / (k * k * v), 0.2), 2.0 * s.dt) << sizes;
  }
}

// Tsuji's dashpot with α from e: the head-on e is the scene's, for any impact speed and size.
TEST(HertzLaw, HeadOnDampedCollisionGivesItsRestitutionAtAnySpeed) {
  for (double e : {0.9, 0.6, 0.3}) {
    for (double v : {0.005, 0.05}) {
      for (const char* sizes : {"monodisperse", "bidisperse,ratio=1.4,fraction=0.5"}) {
        Scene s = frictionless("hertz", e, 0.0025);
        s.sizes = size_distribution_from_string(sizes);
        const Collision c = collide(s, 0.0, v);
        EXPECT_NEAR(restitution_of(c.record), e, 2e-3) << "e " << e << " v " << v << " " << sizes;
      }
    }
  }
}

// The Hooke dashpot γ_n = 2 ζ √(κ m_ij) of each pair's own mass: every pair has restitution e.
TEST(HookeLaw, DashpotGivesEveryPairItsRestitution) {
  for (double e : {0.8, 0.4}) {
    Scene s = frictionless("hooke", e, 0.0025);
    s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
    const Collision c = collide(s, 0.0);
    ASSERT_NE(c.ri, c.rj);
    EXPECT_NEAR(restitution_of(c.record), e, 0.4 * s.dt) << "e " << e;
  }
}

// Static friction: on the sticking branch the spring stores the tangential motion and gives it
// back, so the slip reverses (β > 0), where the memoryless capped law only stops it (β ≈ 0).
// On the sliding branch both follow Walton–Braun.
TEST(SpringLaw, StickingCollisionsReboundWhereCoulombOnlyStops) {
  const double mu = 0.5;
  const double theta0 = std::atan(6.0 * mu);
  Scene coulomb;
  coulomb.mu = mu;
  coulomb.dt = 0.005;
  Scene spring = coulomb;
  spring.tangential = "spring";
  for (double theta : {0.2 * theta0, 0.5 * theta0}) {
    const double capped = roughness(collide(coulomb, theta).record);
    const double springy = roughness(collide(spring, theta).record);
    EXPECT_NEAR(capped, 0.0, 0.02) << "theta " << theta;
    EXPECT_GT(springy, 0.2) << "theta " << theta;
  }
  const double theta = 0.5 * (theta0 + M_PI / 2);
  const CollisionRecord r = collide(spring, theta).record;
  const double measured = std::atan(std::abs(r.pre.xi_t) / r.pre.xi_n);
  EXPECT_NEAR(roughness(r), -1.0 + 6.0 * mu / std::tan(measured), 0.03);
}

// A spring's memory is zero when a contact begins and is zeroed when it ends: the same pair
// colliding twice starts from zero, and no memory is left between the collisions.
TEST(SpringLaw, MemoryIsZeroedWhenTheContactEnds) {
  Scene s;
  s.tangential = "spring";
  s.mu = 0.4;
  s.box = 20.0;
  s.nu = 2.0 * M_PI / 400.0;
  s.gamma_dot = 0.0;
  s.dt = 0.005;
  Simulation sim(s);
  Particles p = sim.particles();
  p.x = {9.0, 11.05};
  p.y = {10.0, 9.98};
  p.vx = {0.0, -0.01};
  p.vy = {0.0, 0.004};
  p.omega = {0.0, 0.0};
  sim.set_particles(p);
  bool touched = false, released = false;
  for (int k = 0; k < 6000 && !released; ++k) {
    sim.advance(1);
    const bool touching = !sim.contact_history().touching().empty();
    if (touching) {
      touched = true;
      const auto& h = sim.contact_history();
      const double* s0 = h.values() + h.touching()[0] * h.width();
      EXPECT_TRUE(s0[0] != 0.0 || s0[1] != 0.0) << "the spring is stretched in contact";
    } else if (touched) {
      released = true;
      const auto& h = sim.contact_history();
      for (std::size_t q = 0; q < sim.neighbour_list().pair_count() * h.width(); ++q)
        EXPECT_EQ(h.values()[q], 0.0) << "memory left after the contact ended";
    }
  }
  EXPECT_TRUE(released);
}

TEST(ContactLaws, DeclareTheirParametersWithRangesAndHistory) {
  ASSERT_EQ(normal_laws().size(), 2u);
  ASSERT_EQ(tangential_laws().size(), 2u);
  const LawDescription* spring = find_law(tangential_laws(), "spring");
  ASSERT_NE(spring, nullptr);
  EXPECT_EQ(spring->history_size, 3u);
  EXPECT_EQ(find_law(tangential_laws(), "coulomb")->history_size, 0u);
  bool stiffness = false;
  for (const ParameterSpec* p : spring->parameters)
    if (p->name == "tangential_stiffness") {
      stiffness = true;
      EXPECT_EQ(p->allowed(), "in (0, 1]");
      EXPECT_TRUE(p->allows(2.0 / 7.0));
      EXPECT_FALSE(p->allows(0.0));
      EXPECT_FALSE(p->allows(std::nan("")));
    }
  EXPECT_TRUE(stiffness);
  EXPECT_EQ(find_law(normal_laws(), "hertz")->parameters[0]->name, "restitution");
}

TEST(ContactLaws, ASceneNamesItsLawsAndIsRefusedForAnUnknownOne) {
  Scene s;
  s.normal = "hertz";
  s.tangential = "spring";
  EXPECT_NO_THROW(validate(s));
  const EffectSet e = effects_of(s);
  EXPECT_EQ(e.normal, "hertz");
  EXPECT_EQ(e.tangential, "spring");
  s.normal = "jkr";
  try {
    validate(s);
    FAIL() << "an unknown normal law was accepted";
  } catch (const SceneError& error) {
    EXPECT_EQ(error.key(), "normal");
    EXPECT_NE(std::string(error.what()).find("'hooke' or 'hertz'"), std::string::npos)
        << error.what();
  }
  s.normal = "hooke";
  s.tangential_stiffness = 1.5;
  try {
    validate(s);
    FAIL() << "κ_t/κ_n = 1.5 was accepted";
  } catch (const SceneError& error) {
    EXPECT_EQ(error.key(), "tangential_stiffness");
    EXPECT_NE(std::string(error.what()).find("in (0, 1]"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace spinshear::engine
