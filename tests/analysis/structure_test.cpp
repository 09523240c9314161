// The hexatic order ψ6 of the engine's samples (physics.md §6) on configurations with known
// answers, and the structure table (figure 9) that shows it with Z against ν.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <vector>

#include "spinshear/analysis/figures.hpp"
#include "spinshear/engine/bond_order.hpp"
#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"
#include "support/brute_force_bond_order.hpp"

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

// A sheared, torqued state after `steps` steps: the Lees–Edwards offset is not a multiple of a
// cell, so pairs across the sheared boundary are found in four columns.
se::Simulation sheared(double box, double nu, std::uint64_t steps) {
  se::Scene scene;
  scene.box = box;
  scene.nu = nu;
  scene.gamma_dot = 5e-3;
  scene.tau = 1e-5;
  scene.dt = 0.01;
  scene.seed = 7;
  se::Simulation sim(scene);
  sim.advance(steps);
  return sim;
}

}  // namespace

TEST(BondOrder, TheCellPassGivesTheAngleSumsToRounding) {
  // Dilute, fluid, dense, near jamming; a box of three cells (L = 8.4) and one of four; unsheared.
  struct State {
    double box, nu;
    std::uint64_t steps;
  };
  for (const State& state : {State{40.0, 0.3, 3000}, State{40.0, 0.7, 3000}, State{40.0, 0.8, 2000},
                             State{60.0, 0.84, 500}, State{8.4, 0.5, 700}, State{11.3, 0.6, 900}}) {
    const se::Simulation sim = sheared(state.box, state.nu, state.steps);
    SCOPED_TRACE("L = " + std::to_string(state.box) + ", nu = " + std::to_string(state.nu) +
                 ", offset " + std::to_string(sim.offset()));
    EXPECT_GT(sim.offset(), 0.0);
    const se::BondOrder cells = se::bond_order(sim),
                        reference = spinshear::test_support::brute_force_bond_order(sim);
    EXPECT_NEAR(cells.local, reference.local, 1e-12);
    EXPECT_NEAR(cells.global, reference.global, 1e-12);
    EXPECT_EQ(cells.crystalline_fraction, reference.crystalline_fraction);
    EXPECT_GT(reference.local, 0.1);
  }
}

TEST(PairDistribution, TheCellPassCountsEveryPairOnceAsBruteForce) {
  // g(r)'s counts are integers: the cell pass must give exactly the counts of all pairs.
  for (double box : {9.0, 13.0, 40.0}) {
    se::Simulation sim = sheared(box, 0.7, 1500);
    se::MeasurementOptions options;
    options.gr_range = 4.0;
    se::Measurement measurement(sim, options);
    measurement.add_pair_distribution(sim);
    const double range = std::min(4.0, box / 3.0 * (1.0 - 1e-9));
    std::vector<std::uint64_t> counts(measurement.gr_counts().size(), 0);
    const se::Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const se::Separation s =
            sim.box().minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], sim.offset());
        if (s.dx * s.dx + s.dy * s.dy >= range * range) continue;
        const auto bin =
            static_cast<std::size_t>(std::sqrt(s.dx * s.dx + s.dy * s.dy) / options.gr_bin_width);
        if (bin < counts.size()) ++counts[bin];
      }
    EXPECT_EQ(measurement.gr_counts(), counts) << "L = " << box;
  }
}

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
