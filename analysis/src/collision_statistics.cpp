#include "spinshear/analysis/collision_statistics.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

namespace spinshear::analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

ImpactAngleStatistics impact_angle_statistics(const std::vector<const RunCollisions*>& runs) {
  ImpactAngleStatistics s;
  if (runs.empty()) return s;
  const std::size_t bins = runs.front()->angle_bins.size();
  std::vector<AngleBinSums> pooled(bins);
  for (const RunCollisions* run : runs) {
    if (run->angle_bins.size() != bins) {
      throw std::invalid_argument(
          "impact-angle statistics: runs binned into " + std::to_string(bins) + " and " +
          std::to_string(run->angle_bins.size()) + " bins cannot be pooled");
    }
    s.collisions += run->total;
    s.undefined_angle += run->undefined_angle;
    s.incomplete += run->incomplete;
    for (std::size_t b = 0; b < bins; ++b) pooled[b] = combine(pooled[b], run->angle_bins[b]);
  }
  const double width = 0.5 * std::numbers::pi / static_cast<double>(bins);
  for (const AngleBinSums& p : pooled) {
    s.with_angle += p.angle_count;
    s.roughness_samples += p.roughness_count;
  }
  // §8: P(ϑ) is the density of ϑ over [0, π/2]; β̄(ϑ) and Δβ(ϑ) the mean and standard
  // deviation of β in the bin.
  std::uint64_t weight_total = 0;  // collisions in the bins that have β samples
  s.bins.resize(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    ImpactAngleBin& bin = s.bins[b];
    const AngleBinSums& p = pooled[b];
    bin.theta_lower = width * static_cast<double>(b);
    bin.theta_upper = width * static_cast<double>(b + 1);
    bin.theta = 0.5 * (bin.theta_lower + bin.theta_upper);
    bin.collisions = p.angle_count;
    const double all = static_cast<double>(s.with_angle);
    bin.density = s.with_angle > 0 ? static_cast<double>(p.angle_count) / (all * width) : kNaN;
    bin.density_error =
        s.with_angle > 0 ? std::sqrt(static_cast<double>(p.angle_count)) / (all * width) : kNaN;
    bin.roughness_samples = p.roughness_count;
    const double n = static_cast<double>(p.roughness_count);
    bin.roughness_mean = p.roughness_count > 0 ? p.roughness_mean : kNaN;
    bin.roughness_std = p.roughness_count > 1 ? std::sqrt(p.roughness_m2 / (n - 1.0)) : kNaN;
    bin.roughness_mean_error = p.roughness_count > 1 ? bin.roughness_std / std::sqrt(n) : kNaN;
    if (p.roughness_count > 0) weight_total += p.angle_count;
  }
  // β̄ = ∫ β̄(ϑ) P(ϑ) dϑ: P_b w = n_b / N, N over the bins with β samples.
  double sum = 0.0, variance = 0.0;
  for (const ImpactAngleBin& bin : s.bins) {
    if (bin.roughness_samples == 0 || weight_total == 0) continue;
    const double weight = static_cast<double>(bin.collisions) / static_cast<double>(weight_total);
    sum += weight * bin.roughness_mean;
    if (bin.roughness_samples > 1)
      variance += weight * weight * bin.roughness_mean_error * bin.roughness_mean_error;
  }
  s.mean_roughness = weight_total > 0 ? sum : kNaN;
  s.mean_roughness_error = weight_total > 0 ? std::sqrt(variance) : kNaN;
  return s;
}

InterferenceDistribution interference_distribution(const std::vector<const RunCollisions*>& runs) {
  InterferenceDistribution d;
  std::map<std::int64_t, std::uint64_t> counts;
  for (const RunCollisions* run : runs)
    for (const auto& [n, count] : run->interference) {
      if (n < 0) throw std::invalid_argument("interference number below 0: " + std::to_string(n));
      counts[n] += count;
      d.collisions += count;
    }
  if (d.collisions == 0) return d;
  const std::int64_t largest = counts.rbegin()->first;
  const double all = static_cast<double>(d.collisions);
  double mean = 0.0;
  for (std::int64_t n = 0; n <= largest; ++n) {
    InterferenceBin bin;
    bin.interference = n;
    const auto it = counts.find(n);
    bin.collisions = it == counts.end() ? 0 : it->second;
    bin.probability = static_cast<double>(bin.collisions) / all;
    bin.probability_error = std::sqrt(bin.probability * (1.0 - bin.probability) / all);
    mean += static_cast<double>(n) * bin.probability;
    d.bins.push_back(bin);
  }
  d.mean = mean;
  return d;
}

}  // namespace spinshear::analysis
