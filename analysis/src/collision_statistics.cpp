#include "spinshear/analysis/collision_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

namespace spinshear::analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The §8 estimators of pooled block sums (one entry per ϑ bin).
struct BinEstimates {
  std::vector<double> density, mean, regression;
  double mean_roughness = kNaN, weighted_roughness = kNaN;
};

BinEstimates estimates(const std::vector<BlockBinSums>& bins, double width) {
  BinEstimates e;
  std::uint64_t all = 0, weight_total = 0;
  double product = 0.0, squared = 0.0;
  for (const BlockBinSums& b : bins) {
    all += b.angle_count;
    if (b.roughness_count > 0) weight_total += b.angle_count;
    product += b.slip_product;
    squared += b.slip_squared;
  }
  double sum = 0.0;
  for (const BlockBinSums& b : bins) {
    e.density.push_back(
        all > 0 ? static_cast<double>(b.angle_count) / (static_cast<double>(all) * width) : kNaN);
    const double mean =
        b.roughness_count > 0 ? b.roughness_sum / static_cast<double>(b.roughness_count) : kNaN;
    e.mean.push_back(mean);
    e.regression.push_back(b.slip_squared > 0.0 ? -b.slip_product / b.slip_squared : kNaN);
    if (b.roughness_count > 0 && weight_total > 0)
      sum += static_cast<double>(b.angle_count) / static_cast<double>(weight_total) * mean;
  }
  if (weight_total > 0) e.mean_roughness = sum;
  if (squared > 0.0) e.weighted_roughness = -product / squared;
  return e;
}

void add(std::vector<BlockBinSums>& total, const std::vector<BlockBinSums>& part, double sign) {
  for (std::size_t b = 0; b < total.size(); ++b) {
    auto count = [&](std::uint64_t t, std::uint64_t p) { return sign > 0 ? t + p : t - p; };
    total[b].angle_count = count(total[b].angle_count, part[b].angle_count);
    total[b].roughness_count = count(total[b].roughness_count, part[b].roughness_count);
    total[b].roughness_sum += sign * part[b].roughness_sum;
    total[b].slip_product += sign * part[b].slip_product;
    total[b].slip_squared += sign * part[b].slip_squared;
  }
}

// Jackknife standard error of θ over units: √((U − 1)/U Σ_u (θ_(u) − θ̄)²), θ_(u) the estimate
// without unit u; NaN when any leave-one-out estimate is undefined or there are fewer than 2.
double jackknife_error(const std::vector<double>& leave_one_out) {
  const std::size_t n = leave_one_out.size();
  if (n < 2) return kNaN;
  double mean = 0.0;
  for (double x : leave_one_out) {
    if (!std::isfinite(x)) return kNaN;
    mean += x;
  }
  mean /= static_cast<double>(n);
  double sum = 0.0;
  for (double x : leave_one_out) sum += (x - mean) * (x - mean);
  return std::sqrt(static_cast<double>(n - 1) / static_cast<double>(n) * sum);
}

// The median of a histogram of kRoughnessCells cells (plus under- and overflow), interpolated
// linearly inside its cell; NaN when empty or when the median is in the under- or overflow.
double histogram_median(const std::vector<std::uint64_t>& cells) {
  std::uint64_t total = 0;
  for (auto c : cells) total += c;
  if (total == 0) return kNaN;
  const double half = 0.5 * static_cast<double>(total);
  double below = 0.0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const double here = static_cast<double>(cells[k]);
    if (below + here >= half) {
      if (k == 0 || k + 1 == cells.size()) return kNaN;
      const double fraction = here > 0 ? (half - below) / here : 0.5;
      return kRoughnessCellLow + kRoughnessCellWidth * (static_cast<double>(k - 1) + fraction);
    }
    below += here;
  }
  return kNaN;
}

}  // namespace

ImpactAngleStatistics impact_angle_statistics(const std::vector<const RunCollisions*>& runs) {
  ImpactAngleStatistics s;
  if (runs.empty()) return s;
  const std::size_t bins = runs.front()->angle_bins.size();
  std::vector<AngleBinSums> pooled(bins);
  std::vector<std::vector<std::uint64_t>> histogram(
      bins, std::vector<std::uint64_t>(kRoughnessCells + 2));
  // The jackknife units: every (run, time block) with collisions; without blocks (a run read
  // without them) the errors fall back to the independent ones.
  std::vector<const std::vector<BlockBinSums>*> units;
  bool every_run_has_blocks = true;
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
    if (run->blocks.empty()) every_run_has_blocks = false;
    for (const CollisionBlock& block : run->blocks) {
      if (block.bins.size() != bins)
        throw std::invalid_argument("impact-angle blocks: bad binning");
      if (std::any_of(block.bins.begin(), block.bins.end(),
                      [](const BlockBinSums& b) { return b.angle_count > 0; }))
        units.push_back(&block.bins);
    }
    if (run->roughness_histogram.size() == bins)
      for (std::size_t b = 0; b < bins; ++b)
        for (std::size_t k = 0; k < histogram[b].size() && k < run->roughness_histogram[b].size();
             ++k)
          histogram[b][k] += run->roughness_histogram[b][k];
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
    bin.density_error_independent =
        s.with_angle > 0 ? std::sqrt(static_cast<double>(p.angle_count)) / (all * width) : kNaN;
    bin.roughness_samples = p.roughness_count;
    const double n = static_cast<double>(p.roughness_count);
    bin.roughness_mean = p.roughness_count > 0 ? p.roughness_mean : kNaN;
    bin.roughness_std = p.roughness_count > 1 ? std::sqrt(p.roughness_m2 / (n - 1.0)) : kNaN;
    bin.roughness_mean_error_independent =
        p.roughness_count > 1 ? bin.roughness_std / std::sqrt(n) : kNaN;
    bin.roughness_median = histogram_median(histogram[b]);
    bin.roughness_regression = kNaN;
    bin.roughness_regression_error = kNaN;
    if (p.roughness_count > 0) weight_total += p.angle_count;
  }
  // β̄ = ∫ β̄(ϑ) P(ϑ) dϑ: P_b w = n_b / N, N over the bins with β samples. Treating collisions as
  // independent, the weights are multinomial: Var β̄ = Σ w_b² Δβ_b²/m_b + Σ w_b (β̄_b − β̄)² / N.
  double sum = 0.0;
  for (const ImpactAngleBin& bin : s.bins)
    if (bin.roughness_samples > 0 && weight_total > 0)
      sum += static_cast<double>(bin.collisions) / static_cast<double>(weight_total) *
             bin.roughness_mean;
  double within = 0.0, between = 0.0;
  for (const ImpactAngleBin& bin : s.bins) {
    if (bin.roughness_samples == 0 || weight_total == 0) continue;
    const double weight = static_cast<double>(bin.collisions) / static_cast<double>(weight_total);
    if (bin.roughness_samples > 1)
      within += weight * weight * bin.roughness_mean_error_independent *
                bin.roughness_mean_error_independent;
    between += weight * (bin.roughness_mean - sum) * (bin.roughness_mean - sum);
  }
  s.mean_roughness = weight_total > 0 ? sum : kNaN;
  s.mean_roughness_error_independent =
      weight_total > 0 ? std::sqrt(within + between / static_cast<double>(weight_total)) : kNaN;

  // The block sums: the regression estimates, β̄_w and the jackknife errors.
  if (!every_run_has_blocks) units.clear();
  std::vector<BlockBinSums> total(bins);
  for (const auto* unit : units) add(total, *unit, 1.0);
  const BinEstimates full = estimates(total, width);
  s.weighted_roughness = units.empty() ? kNaN : full.weighted_roughness;
  for (std::size_t b = 0; b < bins && !units.empty(); ++b)
    s.bins[b].roughness_regression = full.regression[b];
  s.error_units = units.size();
  if (units.size() >= 2) {
    std::vector<BinEstimates> leave(units.size());
    for (std::size_t u = 0; u < units.size(); ++u) {
      std::vector<BlockBinSums> rest = total;
      add(rest, *units[u], -1.0);
      leave[u] = estimates(rest, width);
    }
    auto error_of = [&](const std::function<double(const BinEstimates&)>& field) {
      std::vector<double> values;
      for (const BinEstimates& e : leave) values.push_back(field(e));
      return jackknife_error(values);
    };
    for (std::size_t b = 0; b < bins; ++b) {
      s.bins[b].density_error = error_of([b](const BinEstimates& e) { return e.density[b]; });
      s.bins[b].roughness_mean_error = error_of([b](const BinEstimates& e) { return e.mean[b]; });
      s.bins[b].roughness_regression_error =
          error_of([b](const BinEstimates& e) { return e.regression[b]; });
    }
    s.mean_roughness_error = error_of([](const BinEstimates& e) { return e.mean_roughness; });
    s.weighted_roughness_error =
        error_of([](const BinEstimates& e) { return e.weighted_roughness; });
    s.error_method = "jackknife over " + std::to_string(units.size()) +
                     " time blocks (runs cut into equal spans of first_step)";
  } else {
    for (ImpactAngleBin& bin : s.bins) {
      bin.density_error = bin.density_error_independent;
      bin.roughness_mean_error = bin.roughness_mean_error_independent;
    }
    s.mean_roughness_error = s.mean_roughness_error_independent;
    s.weighted_roughness_error = kNaN;
    s.error_method = "collisions taken as independent (fewer than 2 time blocks)";
  }
  return s;
}

InterferenceDistribution interference_distribution(const std::vector<const RunCollisions*>& runs) {
  InterferenceDistribution d;
  std::map<std::int64_t, std::uint64_t> counts;
  std::vector<const std::map<std::int64_t, std::uint64_t>*> units;
  bool every_run_has_blocks = !runs.empty();
  for (const RunCollisions* run : runs) {
    for (const auto& [n, count] : run->interference) {
      if (n < 0) throw std::invalid_argument("interference number below 0: " + std::to_string(n));
      counts[n] += count;
      d.collisions += count;
    }
    if (run->blocks.empty()) every_run_has_blocks = false;
    for (const CollisionBlock& block : run->blocks)
      if (!block.interference.empty()) units.push_back(&block.interference);
  }
  if (d.collisions == 0) return d;
  if (!every_run_has_blocks) units.clear();
  const std::int64_t largest = counts.rbegin()->first;
  const double all = static_cast<double>(d.collisions);
  double mean = 0.0;
  for (std::int64_t n = 0; n <= largest; ++n) {
    InterferenceBin bin;
    bin.interference = n;
    const auto it = counts.find(n);
    bin.collisions = it == counts.end() ? 0 : it->second;
    bin.probability = static_cast<double>(bin.collisions) / all;
    bin.probability_error_independent = std::sqrt(bin.probability * (1.0 - bin.probability) / all);
    bin.probability_error = bin.probability_error_independent;
    if (units.size() >= 2) {
      std::vector<double> leave;
      for (const auto* unit : units) {
        std::uint64_t here = 0, unit_all = 0;
        for (const auto& [k, count] : *unit) {
          unit_all += count;
          if (k == n) here = count;
        }
        const double rest = all - static_cast<double>(unit_all);
        leave.push_back(rest > 0 ? (static_cast<double>(bin.collisions - here)) / rest : kNaN);
      }
      bin.probability_error = jackknife_error(leave);
    }
    mean += static_cast<double>(n) * bin.probability;
    d.bins.push_back(bin);
  }
  d.mean = mean;
  d.error_units = units.size();
  d.error_method = units.size() >= 2
                       ? "jackknife over " + std::to_string(units.size()) +
                             " time blocks (runs cut into equal spans of first_step)"
                       : "binomial, collisions taken as independent (fewer than 2 time blocks)";
  return d;
}

}  // namespace spinshear::analysis
