// ψ6 from the list kept between samples (bond_pairs.hpp) against every pair by brute force, at
// the states the structure observables meet (physics.md §6), sample after sample as a run takes
// them; and the same bits from a list built at any time, as a resumed run needs.
#include "spinshear/engine/bond_order.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "bond_pairs.hpp"
#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"
#include "support/brute_force_bond_order.hpp"

namespace se = spinshear::engine;

namespace {

// Equal within rounding: relative 1e-12, or 1e-14 near zero.
void expect_rounding(double value, double reference, const char* what) {
  EXPECT_LE(std::abs(value - reference), std::max(1e-12 * std::abs(reference), 1e-14))
      << what << ": " << value << " against " << reference;
}

struct State {
  std::string name;
  double box, nu, gamma_dot;
  std::uint64_t steps;
  const char* sizes = "monodisperse";
};

se::Simulation prepared(const State& state) {
  se::Scene scene;
  scene.box = state.box;
  scene.nu = state.nu;
  scene.gamma_dot = state.gamma_dot;
  scene.tau = 1e-5;
  scene.dt = 0.01;
  scene.seed = 11;
  scene.sizes = se::size_distribution_from_string(state.sizes);
  se::Simulation sim(scene);
  sim.advance(state.steps);
  return sim;
}

// Dilute, fluid, dense and crystallising, of two sizes, the offset half the box, and boxes so
// small that the list's cells are three or four, that its radius exceeds L/3 (every pair) or
// that the cutoff itself is capped at L/3.
const std::vector<State>& states() {
  static const std::vector<State> all = {
      {"dilute", 40.0, 0.1, 5e-3, 800},
      {"fluid", 40.0, 0.7, 5e-3, 2000},
      {"crystallising", 40.0, 0.8, 1e-3, 3000},
      {"bidisperse", 40.0, 0.75, 5e-3, 1500, "bidisperse,ratio=1.4,fraction=0.5"},
      {"offset mid-box", 30.0, 0.7, 5e-3, 11000},
      {"three cells", 11.3, 0.6, 5e-3, 900},
      {"four cells", 13.0, 0.6, 5e-3, 900},
      {"tiny", 8.4, 0.6, 5e-3, 700},
      {"capped", 8.0, 0.5, 5e-3, 700},
  };
  return all;
}

}  // namespace

TEST(BondOrder, EqualsTheBruteForceSumsSampleAfterSample) {
  for (const State& state : states()) {
    se::Simulation sim = prepared(state);
    const std::uint64_t builds = se::thread_bond_pairs().builds();
    for (int sample = 0; sample < 12; ++sample) {
      SCOPED_TRACE(state.name + ", sample " + std::to_string(sample) + ", offset " +
                   std::to_string(sim.offset()));
      const se::BondOrder order = se::bond_order(sim),
                          reference = spinshear::test_support::brute_force_bond_order(sim);
      expect_rounding(order.local, reference.local, "local");
      expect_rounding(order.global, reference.global, "global");
      EXPECT_EQ(order.crystalline_fraction, reference.crystalline_fraction);
      sim.advance(50);
    }
    // The list was kept between samples (built at most a few times in 12).
    EXPECT_LT(se::thread_bond_pairs().builds() - builds, 6u) << state.name;
  }
  // The crystallising state has crystalline disks, the others some order.
  const se::BondOrder dense = se::bond_order(prepared(states()[2]));
  EXPECT_GT(dense.crystalline_fraction, 0.05);
  EXPECT_GT(dense.local, 0.4);
}

TEST(BondOrder, AListBuiltAtAnyTimeGivesTheSameBits) {
  // A run resumed from a checkpoint builds its list at its first sample: its ψ6 must be the
  // uninterrupted run's, whose list is older. A new thread has a list of its own, built now.
  for (const State& state : {states()[1], states()[3], states()[4]}) {
    se::Simulation sim = prepared(state);
    (void)se::bond_order(sim);
    for (int sample = 0; sample < 4; ++sample) {
      sim.advance(200);
      const se::BondOrder kept = se::bond_order(sim);
      se::BondOrder fresh;
      std::thread([&] { fresh = se::bond_order(sim); }).join();
      EXPECT_EQ(kept.local, fresh.local) << state.name;
      EXPECT_EQ(kept.global, fresh.global) << state.name;
      EXPECT_EQ(kept.crystalline_fraction, fresh.crystalline_fraction) << state.name;
    }
  }
}

TEST(BondPairs, HoldsEveryPairWithinTheReachAsTheDisksMove) {
  // Large steps between the updates (up to a strain of 0.05 and a move of the list's skin), a
  // change of box and of disks: the list must hold every pair within the reach, or rebuild.
  se::BondPairs pairs(0.3);
  for (const State& state : {states()[1], states()[4], states()[5]}) {
    se::Simulation sim = prepared(state);
    const double reach = std::min(2.8, sim.box().length() / 3.0 * (1.0 - 1e-9));
    for (std::uint64_t steps : {0, 1, 20, 100, 300, 1000}) {
      sim.advance(steps);
      const se::Particles& p = sim.particles();
      pairs.update(p, sim.box(), sim.offset(), reach);
      std::size_t missing = 0, within = 0;
      for (std::uint32_t i = 0; i < p.size(); ++i)
        for (std::uint32_t j = i + 1; j < p.size(); ++j) {
          const se::Separation s =
              sim.box().minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], sim.offset());
          if (s.dx * s.dx + s.dy * s.dy >= reach * reach) continue;
          ++within;
          const auto* row = pairs.partner().data();
          bool listed = false;
          for (std::uint32_t k = pairs.start()[i]; k < pairs.start()[i + 1]; ++k)
            listed = listed || row[k] == j;
          missing += listed ? 0 : 1;
        }
      EXPECT_GT(within, 0u) << state.name;
      EXPECT_EQ(missing, 0u) << state.name << " after " << steps << " steps";
      // Rows ascending: one order whenever the list was built.
      for (std::uint32_t i = 0; i < p.size(); ++i)
        for (std::uint32_t k = pairs.start()[i]; k + 1 < pairs.start()[i + 1]; ++k)
          ASSERT_LT(pairs.partner()[k], pairs.partner()[k + 1]);
    }
  }
}

TEST(PairDistribution, TheCellPassCountsEveryPairSampleAfterSample) {
  // g(r)'s counts are integers: over the samples, at these states, they must be exactly those of
  // every pair by brute force.
  for (const State& state : {states()[0], states()[1], states()[4], states()[6]}) {
    se::Simulation sim = prepared(state);
    se::MeasurementOptions options;
    se::Measurement measurement(sim, options);
    const double range = std::min(options.gr_range, sim.box().length() / 3.0 * (1.0 - 1e-9));
    std::vector<std::uint64_t> counts(measurement.gr_counts().size(), 0);
    for (int sample = 0; sample < 6; ++sample) {
      measurement.add_pair_distribution(sim);
      const se::Particles& p = sim.particles();
      for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) {
          const se::Separation s =
              sim.box().minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], sim.offset());
          const double r_sq = s.dx * s.dx + s.dy * s.dy;
          if (r_sq >= range * range) continue;
          const auto bin = static_cast<std::size_t>(std::sqrt(r_sq) / options.gr_bin_width);
          if (bin < counts.size()) ++counts[bin];
        }
      ASSERT_EQ(measurement.gr_counts(), counts) << state.name << ", sample " << sample;
      sim.advance(100);
    }
  }
}
