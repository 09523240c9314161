// g(r) normalisation and the contact value g0 (physics.md §6).
#include "spinshear/analysis/pair_distribution.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "spinshear/engine/random.hpp"

namespace sa = spinshear::analysis;

namespace {

constexpr double kPi = std::numbers::pi;

// Pair-distance histograms of uniformly random points in a periodic L × L box, minimum image.
struct IdealGasHistograms {
  std::vector<double> coarse;   // [0, L/2), bin width 0.5
  std::vector<double> contact;  // [2, 2.1), bin width 0.02
};

IdealGasHistograms sample_ideal_gas(std::size_t particles, double box_side, int samples,
                                    std::uint64_t seed) {
  IdealGasHistograms h;
  h.coarse.assign(static_cast<std::size_t>(0.5 * box_side / 0.5), 0.0);
  h.contact.assign(5, 0.0);
  spinshear::engine::Random random(seed, 11);
  std::vector<double> x(particles), y(particles);
  for (int s = 0; s < samples; ++s) {
    for (std::size_t i = 0; i < particles; ++i) {
      x[i] = random.uniform(0.0, box_side);
      y[i] = random.uniform(0.0, box_side);
    }
    for (std::size_t i = 0; i < particles; ++i) {
      for (std::size_t j = i + 1; j < particles; ++j) {
        double dx = x[j] - x[i];
        double dy = y[j] - y[i];
        dx -= box_side * std::round(dx / box_side);
        dy -= box_side * std::round(dy / box_side);
        const double r = std::sqrt(dx * dx + dy * dy);
        if (r < 0.5 * box_side) h.coarse[static_cast<std::size_t>(r / 0.5)] += 1.0;
        if (r >= 2.0 && r < 2.1)
          h.contact[std::min<std::size_t>(4, static_cast<std::size_t>((r - 2.0) / 0.02))] += 1.0;
      }
    }
  }
  return h;
}

}  // namespace

TEST(PairDistribution, NormalisationByHand) {
  // N = 3, A = 100, bin [1, 2), 10 samples, 5 pairs counted.
  // Ideal gas per sample: 3 · π (4 − 1) / 100 = 0.09 π; over 10 samples 0.9 π = 2.827433.
  const auto bins = sa::normalise_pair_distribution({5.0, 0.0}, 1.0, 1.0, 10, 3, 100.0);
  ASSERT_EQ(bins.size(), 2u);
  EXPECT_DOUBLE_EQ(bins[0].r_lower, 1.0);
  EXPECT_DOUBLE_EQ(bins[0].r_upper, 2.0);
  EXPECT_DOUBLE_EQ(bins[0].r_centre, 1.5);
  EXPECT_NEAR(bins[0].ideal_gas_pairs, 0.9 * kPi, 1e-14);
  EXPECT_NEAR(bins[0].g, 5.0 / (0.9 * kPi), 1e-14);
  EXPECT_NEAR(bins[0].g_error, std::sqrt(5.0) / (0.9 * kPi), 1e-14);
  // Empty bin [2, 3): ideal gas 10 · 3 · π (9 − 4)/100 = 1.5 π; error of one count.
  EXPECT_DOUBLE_EQ(bins[1].g, 0.0);
  EXPECT_NEAR(bins[1].g_error, 1.0 / (1.5 * kPi), 1e-14);
}

TEST(PairDistribution, RejectsHistogramsBeyondHalfTheBox) {
  // L = 10: the minimum image is valid up to r = 5.
  EXPECT_NO_THROW(
      sa::normalise_pair_distribution(std::vector<double>(10, 1.0), 0.0, 0.5, 1, 10, 100.0));
  EXPECT_THROW(
      sa::normalise_pair_distribution(std::vector<double>(11, 1.0), 0.0, 0.5, 1, 10, 100.0),
      std::invalid_argument);
  EXPECT_THROW(sa::normalise_pair_distribution({1.0}, 0.0, 0.5, 0, 10, 100.0),
               std::invalid_argument);
  EXPECT_THROW(sa::normalise_pair_distribution({-1.0}, 0.0, 0.5, 1, 10, 100.0),
               std::invalid_argument);
}

TEST(PairDistribution, IdealGasIsOneWithinItsNoise) {
  const std::size_t particles = 400;
  const double box_side = 40.0;
  const int coarse_samples = 20;
  const IdealGasHistograms h = sample_ideal_gas(particles, box_side, coarse_samples, 77);
  const auto bins = sa::normalise_pair_distribution(h.coarse, 0.0, 0.5, coarse_samples, particles,
                                                    box_side * box_side);
  ASSERT_EQ(bins.size(), 40u);
  double chi_squared = 0.0;
  for (const auto& bin : bins) {
    EXPECT_NEAR(bin.g, 1.0, 4.0 * bin.g_error) << "bin at r = " << bin.r_centre;
    chi_squared += (bin.g - 1.0) * (bin.g - 1.0) / (bin.g_error * bin.g_error);
  }
  // 40 bins: χ² has mean 40 and standard deviation √80 ≈ 9.
  EXPECT_LT(chi_squared, 40.0 + 4.0 * std::sqrt(80.0));
  EXPECT_GT(chi_squared, 40.0 - 4.0 * std::sqrt(80.0));
}

TEST(PairDistribution, IdealGasContactValueIsOne) {
  const std::size_t particles = 400;
  const double box_side = 40.0;
  const int samples = 150;
  const IdealGasHistograms h = sample_ideal_gas(particles, box_side, samples, 78);
  const auto bins = sa::normalise_pair_distribution(h.contact, 2.0, 0.02, samples, particles,
                                                    box_side * box_side);
  const sa::ContactValue contact = sa::contact_value(bins);
  EXPECT_DOUBLE_EQ(contact.fit_window, 0.1);
  EXPECT_EQ(contact.bins_used, 5u);
  EXPECT_TRUE(contact.fit.fit.weighted);
  EXPECT_GT(contact.g0_error, 0.0);
  EXPECT_LT(contact.g0_error, 0.1);
  EXPECT_NEAR(contact.g0, 1.0, 4.0 * contact.g0_error);
}

TEST(PairDistribution, ContactValueExtrapolatesALinearProfile) {
  // g(r) = 3 − 5 (r − 2) in bins of 0.02 from r = 1.9 (overlapping disks) to 2.3:
  // only the 5 bins inside [2, 2.1] enter, and the extrapolation to r = 2 gives 3.
  std::vector<sa::PairDistributionBin> bins;
  for (int k = 0; k < 20; ++k) {
    sa::PairDistributionBin bin;
    bin.r_lower = 1.9 + 0.02 * k;
    bin.r_upper = bin.r_lower + 0.02;
    bin.r_centre = bin.r_lower + 0.01;
    bin.g = bin.r_centre < 2.0 ? 0.5 : 3.0 - 5.0 * (bin.r_centre - 2.0);
    bin.g_error = 0.05;
    bins.push_back(bin);
  }
  const sa::ContactValue contact = sa::contact_value(bins);
  EXPECT_EQ(contact.bins_used, 5u);
  EXPECT_NEAR(contact.g0, 3.0, 1e-12);
  EXPECT_NEAR(contact.fit.slope, -5.0, 1e-10);
  // A wider window takes more bins; a window holding a single bin is refused.
  EXPECT_EQ(sa::contact_value(bins, 1.0, 0.2).bins_used, 10u);
  EXPECT_THROW(sa::contact_value(bins, 1.0, 0.03), std::invalid_argument);
}
