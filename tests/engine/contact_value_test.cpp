// The contact value g0 with its window tied to the contact peak (physics.md §6 and §13): exact
// on synthetic pair densities of known contact value, and stable within 5 % when its window or
// its bin width is halved or doubled, in sheared states at ν = 0.1, 0.7, 0.8 and 0.85 (small
// boxes, short windows; at ν = 0.85 the smallest box a random packing fills, L = 45a, where the
// state crystallises; docs/physics.md §13 has the study's boxes); 1 for an ideal gas of two
// sizes.
#include "spinshear/engine/contact_value.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/protocol.hpp"
#include "spinshear/engine/random.hpp"

namespace spinshear::engine {
namespace {

// Pairs of an ideal gas in a box of area A whose density near contact is g(x) = 1 + A e^(−x/λ),
// x = r − 2a (λ = ∞: flat): drawn by rejection from the ideal gas's r dr over [2a, 2a + 0.4a].
ContactValueEstimator synthetic(double excess, double decay, int evaluations, std::uint64_t seed) {
  const double area = 1e4, pairs = 1e7;
  ContactValueEstimator estimator(4.0, pairs, area);
  Random random(seed, 3);
  const double r0 = 2.0, r1 = 2.4;
  // Ideal-gas pairs per evaluation in [r0, r1), and the largest g to reject against.
  const double ideal = pairs * M_PI * (r1 * r1 - r0 * r0) / area;
  const double g_max = 1.0 + excess;
  for (int e = 0; e < evaluations; ++e) {
    std::vector<std::uint64_t> evaluation = ContactValueEstimator::empty_evaluation();
    const auto candidates = static_cast<int>(ideal * g_max);
    for (int c = 0; c < candidates; ++c) {
      const double r = std::sqrt(r0 * r0 + random.uniform(0.0, 1.0) * (r1 * r1 - r0 * r0));
      const double g =
          1.0 + (std::isfinite(decay) ? excess * std::exp(-(r - 2.0) / decay) : excess);
      if (random.uniform(0.0, g_max) < g) ContactValueEstimator::count_pair(evaluation, r);
    }
    estimator.add_evaluation(evaluation);
  }
  return estimator;
}

TEST(ContactValue, FindsTheContactValueOfAPeakOfAnyWidth) {
  // A peak of half width λ ln 2 gets a window of about λ/10; a flat g the widest window.
  struct Case {
    double excess, decay;
  };
  for (const Case c : {Case{48.0, 0.015}, Case{99.0, 0.005}, Case{8.0, 0.12},
                       Case{0.2, std::numeric_limits<double>::infinity()}}) {
    const ContactValueEstimator estimator = synthetic(c.excess, c.decay, 20, 7);
    const ContactWindowChoice choice = estimator.choose();
    const BlockEstimate e = estimator.estimate(choice.rung);
    SCOPED_TRACE(testing::Message() << "g0 = " << 1 + c.excess << ", decay " << c.decay
                                    << ": window " << choice.window << ", g0 " << e.mean);
    EXPECT_NEAR(choice.g0, 1.0 + c.excess, 0.03 * (1.0 + c.excess));
    EXPECT_DOUBLE_EQ(choice.g0, e.mean);  // linear in the counts: the mean of the evaluations
    if (std::isfinite(c.decay)) {
      EXPECT_NEAR(choice.peak_width, c.decay * std::log(2.0), 0.2 * c.decay);
      EXPECT_LE(choice.window, c.decay * std::log(2.0) / 4.0);
      EXPECT_GE(choice.window, c.decay * std::log(2.0) / 16.0);
    } else {
      EXPECT_TRUE(std::isinf(choice.peak_width));
      EXPECT_DOUBLE_EQ(choice.window, 0.1);
    }
  }
}

TEST(ContactValue, RungsOutsideThePairSearchAreNotUsed) {
  // Pairs are searched only up to 2.05a: no window beyond 0.05a, no peak width beyond it.
  ContactValueEstimator estimator(2.05, 1e6, 1e4);
  EXPECT_EQ(estimator.first_usable_rung(), 3u);
  std::vector<std::uint64_t> evaluation = ContactValueEstimator::empty_evaluation();
  ContactValueEstimator::count_pair(evaluation, 2.001);
  estimator.add_evaluation(evaluation);
  EXPECT_LE(estimator.choose().window, 0.05);
}

// Disks of two sizes at the positions of an ideal gas: g and g0 are 1 in the scaled distance
// 2a r / (r_i + r_j) over the pair weight Σ_{i<j} ((r_i + r_j)/2a)² (physics.md §12); over
// N(N − 1)/2 pairs, or in the plain distance, they would read about 1.5 or miss the pairs of
// large disks.
TEST(ContactValue, IsOneForAnIdealGasOfTwoSizes) {
  Scene s;
  s.nu = 0.3;
  s.box = 80;
  s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  Simulation sim(s);
  Measurement measurement(sim);
  Particles gas = sim.particles();
  Random random(11, 4);
  for (int evaluation = 0; evaluation < 500; ++evaluation) {
    for (std::size_t i = 0; i < gas.size(); ++i) {
      gas.x[i] = random.uniform(0.0, s.box);
      gas.y[i] = random.uniform(0.0, s.box);
    }
    sim.set_particles(gas);
    measurement.add_pair_distribution(sim);
  }
  const Summary m = measurement.summary();
  SCOPED_TRACE(testing::Message() << "g0 " << m.g0.mean << " +- " << m.g0.standard_error
                                  << " in a window of " << m.g0_window.window << "; g0_fit "
                                  << m.g0_fit.mean);
  EXPECT_NEAR(m.g0.mean, 1.0, 0.04);
  EXPECT_NEAR(m.g0_fit.mean, 1.0, 0.04);
  EXPECT_TRUE(std::isinf(m.g0_window.peak_width));  // no peak at contact
  double sum = 0;
  int bins = 0;
  for (std::size_t b = 0; b < m.gr_r.size(); ++b)
    if (m.gr_r[b] > 2.0 && m.gr_r[b] < 3.5) {
      sum += m.gr_g[b];
      ++bins;
    }
  EXPECT_NEAR(sum / bins, 1.0, 0.01);
}

struct DenseCase {
  double nu, box, measure_strain;
};

Summary sheared(const DenseCase& c) {
  Scene s;
  s.nu = c.nu;
  s.box = c.box;
  s.mu = 0.3;
  s.gamma_dot = 1e-3;
  s.seed = 5;
  Simulation sim(s);
  Measurement measurement(sim);
  RunProtocol protocol;
  protocol.warmup_steps = steps_for(2.0, -1, s, "warmup");
  protocol.measure_steps = steps_for(c.measure_strain, -1, s, "measure");
  protocol.gr_interval = 1;  // every sample: counts enough in a small box
  EXPECT_TRUE(run_protocol(sim, measurement, protocol));
  return measurement.summary();
}

TEST(ContactValue, StableWhenWindowOrBinsAreHalvedOrDoubled) {
  for (const DenseCase c : {DenseCase{0.1, 150, 8}, DenseCase{0.7, 30, 3}, DenseCase{0.8, 30, 3},
                            DenseCase{0.85, 45, 2}}) {
    const Summary m = sheared(c);
    const ContactWindowChoice& w = m.g0_window;
    SCOPED_TRACE(testing::Message()
                 << "nu = " << c.nu << ": g0 " << m.g0.mean << " +- " << m.g0.standard_error
                 << " in a window of " << w.window << " (peak half width " << w.peak_width
                 << "); g0_fit " << m.g0_fit.mean);
    ASSERT_TRUE(std::isfinite(m.g0.mean));
    EXPECT_LT(m.g0.standard_error, 0.05 * m.g0.mean);
    for (const double variant : {w.half_window, w.double_window, w.half_bins, w.double_bins})
      EXPECT_NEAR(variant, m.g0.mean, 0.05 * m.g0.mean);
    // The error is stable too: the contact value's fluctuations in time, not the pair counts,
    // make it, so halving or doubling the window moves it little (0.94–1.07× measured at these
    // four states; 15 % allows for the block error's own noise).
    for (const double error : {w.half_window_error, w.double_window_error}) {
      if (std::isnan(error)) continue;  // no wider fit rung (ν = 0.1: the widest is chosen)
      SCOPED_TRACE(testing::Message() << "neighbour's error " << error);
      EXPECT_LT(error, 0.05 * m.g0.mean);
      EXPECT_NEAR(error, m.g0.standard_error, 0.15 * m.g0.standard_error);
    }
    EXPECT_TRUE(std::isfinite(w.half_window_error));
    if (c.nu >= 0.8) {
      // The peak is narrow: the fixed window of 0.1a reads far below the contact value.
      EXPECT_LT(w.window, 0.01);
      EXPECT_GT(m.g0.mean, 1.5 * m.g0_fit.mean);
    }
    if (c.nu <= 0.1) {  // no peak: the widest window, where the fixed fit agrees
      EXPECT_DOUBLE_EQ(w.window, 0.1);
      EXPECT_NEAR(m.g0.mean, m.g0_fit.mean, 0.05 * m.g0.mean);
    }
  }
}

}  // namespace
}  // namespace spinshear::engine
