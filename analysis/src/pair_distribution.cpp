#include "spinshear/analysis/pair_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace spinshear::analysis {

// §6: g(r) = pair histogram / ideal-gas pairs. Per sample an ideal gas of N particles in
// area A puts N(N − 1)/2 · π((r + dr)² − r²)/A of its pairs in the shell [r, r + dr).
std::vector<PairDistributionBin> normalise_pair_distribution(const std::vector<double>& pair_counts,
                                                             double r_min, double bin_width,
                                                             std::uint64_t samples,
                                                             std::uint64_t particle_count,
                                                             double box_area) {
  if (!(r_min >= 0.0) || !std::isfinite(r_min))
    throw std::invalid_argument("g(r): r_min must be >= 0");
  if (!(bin_width > 0.0) || !std::isfinite(bin_width))
    throw std::invalid_argument("g(r): bin width must be > 0");
  if (samples == 0) throw std::invalid_argument("g(r): the number of samples must be >= 1");
  if (particle_count < 2)
    throw std::invalid_argument("g(r): at least 2 particles are needed for a pair");
  if (!(box_area > 0.0) || !std::isfinite(box_area))
    throw std::invalid_argument("g(r): box area must be > 0");
  const double r_max = r_min + bin_width * static_cast<double>(pair_counts.size());
  const double half_box = 0.5 * std::sqrt(box_area);
  if (r_max > half_box * (1.0 + 1e-12)) {
    throw std::invalid_argument(
        "g(r): the histogram reaches r = " + std::to_string(r_max) +
        ", beyond half the box side L/2 = " + std::to_string(half_box) +
        ", where the minimum-image ideal-gas normalisation no longer holds");
  }
  const double n = static_cast<double>(particle_count);
  const double pairs_per_sample = 0.5 * n * (n - 1.0);
  const double sample_count = static_cast<double>(samples);

  std::vector<PairDistributionBin> bins(pair_counts.size());
  for (std::size_t k = 0; k < pair_counts.size(); ++k) {
    const double count = pair_counts[k];
    if (!(count >= 0.0) || !std::isfinite(count)) {
      throw std::invalid_argument("g(r): pair count of bin " + std::to_string(k) +
                                  " must be finite and >= 0");
    }
    PairDistributionBin& bin = bins[k];
    bin.r_lower = r_min + bin_width * static_cast<double>(k);
    bin.r_upper = bin.r_lower + bin_width;
    bin.r_centre = 0.5 * (bin.r_lower + bin.r_upper);
    const double shell_area =
        std::numbers::pi * (bin.r_upper * bin.r_upper - bin.r_lower * bin.r_lower);
    bin.ideal_gas_pairs = sample_count * pairs_per_sample * shell_area / box_area;
    bin.pair_count = count;
    bin.g = count / bin.ideal_gas_pairs;
    bin.g_error = std::sqrt(std::max(count, 1.0)) / bin.ideal_gas_pairs;
  }
  return bins;
}

// §6: g0 by a low-order fit over [2a, 2a + w] (w default 0.1a), here a weighted straight
// line in (r − 2a), whose intercept is the extrapolation to contact.
ContactValue contact_value(const std::vector<PairDistributionBin>& bins, double radius,
                           std::optional<double> fit_window) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("contact value: radius must be > 0");
  const double window = fit_window.value_or(0.1 * radius);
  if (!(window > 0.0) || !std::isfinite(window))
    throw std::invalid_argument("contact value: fit window must be > 0");
  const double contact = 2.0 * radius;
  const double slack = 1e-9 * radius;  // bin edges computed as r_min + k dr carry rounding
  std::vector<MeasuredPoint> points;
  for (const PairDistributionBin& bin : bins) {
    if (bin.r_lower >= contact - slack && bin.r_upper <= contact + window + slack) {
      points.push_back({bin.r_centre - contact, bin.g, bin.g_error});
    }
  }
  if (points.size() < 2) {
    throw std::invalid_argument("contact value: only " + std::to_string(points.size()) +
                                " g(r) bin(s) lie inside [2a, 2a + w] = [" +
                                std::to_string(contact) + ", " + std::to_string(contact + window) +
                                "]; use finer bins or a wider window");
  }
  ContactValue result;
  result.fit = fit_straight_line(points);
  result.g0 = result.fit.intercept;
  result.g0_error = result.fit.intercept_error;
  result.fit_window = window;
  result.bins_used = points.size();
  return result;
}

}  // namespace spinshear::analysis
