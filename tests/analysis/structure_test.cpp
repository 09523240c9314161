// The hexatic order ψ6 of the engine's samples (physics.md §6) on configurations with known
// answers, and the structure table (figure 9) that shows it with Z against ν.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "spinshear/analysis/figures.hpp"
#include "spinshear/engine/bond_order.hpp"
#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"

namespace se = spinshear::engine;
namespace sa = spinshear::analysis;

namespace {

// A simulation of `count` disks in an L × L box, unsheared, with the positions given.
se::Simulation placed(double length, const std::vector<double>& x, const std::vector<double>& y) {
  se::Scene scene;
  scene.box = length;
  scene.nu = static_cast<double>(x.size()) * std::numbers::pi / (length * length);
  scene.mu = 0.0;
  scene.gamma_dot = 0.0;
  scene.dt = 0.01;
  se::Simulation sim(scene);
  se::Particles p = sim.particles();
  EXPECT_EQ(p.size(), x.size());
  p.x = x;
  p.y = y;
  for (auto* v : {&p.vx, &p.vy, &p.omega}) v->assign(x.size(), 0.0);
  sim.set_particles(p);
  return sim;
}

}  // namespace

TEST(BondOrder, SquareLatticeHasNoHexaticOrder) {
  // Spacing 2.5 < 2.8 < 2.5 √2: four neighbours at right angles, Σ exp(6 i θ) = 1 − 1 + 1 − 1 = 0.
  std::vector<double> x, y;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      x.push_back(1.25 + 2.5 * i);
      y.push_back(1.25 + 2.5 * j);
    }
  const se::Simulation sim = placed(20.0, x, y);
  const se::BondOrder order = se::bond_order(sim);
  EXPECT_NEAR(order.local, 0.0, 1e-12);
  EXPECT_NEAR(order.global, 0.0, 1e-12);
  EXPECT_EQ(order.crystalline_fraction, 0.0);
}

TEST(BondOrder, HexagonalLatticeIsFullyOrderedAcrossTheBoundaries) {
  // 26 columns × 30 rows in L = 60: a triangular lattice strained by 0.07 % to fit the box, six
  // neighbours at 2.31a each (the second shell, at 4a, is beyond the cutoff).
  const double length = 60.0, d = length / 26.0, row = length / 30.0;
  std::vector<double> x, y;
  for (int j = 0; j < 30; ++j)
    for (int i = 0; i < 26; ++i) {
      x.push_back(std::fmod(d * (i + 0.25 + 0.5 * (j % 2)), length));
      y.push_back(row * (j + 0.5));
    }
  const se::Simulation sim = placed(length, x, y);
  const se::BondOrder order = se::bond_order(sim);
  EXPECT_NEAR(order.local, 1.0, 1e-4);
  EXPECT_NEAR(order.global, 1.0, 1e-4);
  EXPECT_EQ(order.crystalline_fraction, 1.0);
  // The sample carries it.
  const se::Sample s = se::take_sample(sim, sim.last_contact_sums());
  EXPECT_EQ(s[se::Observable::psi6_local], order.local);
  EXPECT_EQ(s[se::Observable::crystalline_fraction], 1.0);
  EXPECT_EQ(se::name(se::Observable::psi6_global), "psi6_global");
}

TEST(BondOrder, ARandomGasHasLittleGlobalOrder) {
  se::Scene scene;
  scene.box = 60.0;
  scene.nu = 0.3;
  scene.mu = 0.0;
  scene.gamma_dot = 0.0;
  scene.dt = 0.01;
  const se::Simulation sim(scene);
  const se::BondOrder order = se::bond_order(sim);
  EXPECT_GT(order.local, 0.0);
  EXPECT_LT(order.local, 0.8);
  EXPECT_LT(order.global, 0.1);  // ~ 1/√N for N ≈ 340 random orientations
  EXPECT_LT(order.crystalline_fraction, 0.5);
}
