#include "spinshear/engine/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spinshear::engine {

void OnlineBlocking::add(double value) {
  std::size_t level = 0;
  for (;;) {
    if (levels_.size() <= level) levels_.emplace_back();
    Level& current = levels_[level];
    current.sum += value;
    current.sum_sq += value * value;
    ++current.count;
    if (!current.has_pending) {
      current.pending = value;
      current.has_pending = true;
      return;
    }
    value = 0.5 * (current.pending + value);
    current.has_pending = false;
    ++level;
  }
}

void OnlineBlocking::merge_from_raw(const std::vector<double>& series) {
  for (double v : series) add(v);
}

namespace {
struct LevelStats {
  double standard_error;
  double uncertainty;
  std::uint64_t blocks;
};

LevelStats level_stats(const OnlineBlocking::Level& level) {
  const double n = static_cast<double>(level.count);
  if (level.count < 2) return {0.0, 0.0, level.count};
  const double mean = level.sum / n;
  const double variance = std::max(0.0, (level.sum_sq / n - mean * mean) * n / (n - 1.0));
  const double se = std::sqrt(variance / n);
  return {se, se / std::sqrt(2.0 * (n - 1.0)), level.count};
}
}  // namespace

BlockEstimate OnlineBlocking::estimate() const {
  BlockEstimate result;
  if (levels_.empty() || levels_[0].count == 0) return result;
  result.samples = levels_[0].count;
  result.mean = levels_[0].sum / static_cast<double>(levels_[0].count);

  std::vector<LevelStats> stats;
  for (const Level& level : levels_) {
    if (level.count < kMinBlocks) break;
    stats.push_back(level_stats(level));
  }
  if (stats.empty()) {
    // Too few samples for any trustworthy level: report the naive error, unconverged.
    const LevelStats naive = level_stats(levels_[0]);
    result.standard_error = naive.standard_error;
    result.blocks = naive.blocks;
    result.correlation_time = 0.5;
    return result;
  }
  // The plateau: the first level after which the error no longer rises significantly.
  std::size_t chosen = stats.size() - 1;
  bool plateau = false;
  for (std::size_t k = 0; k + 1 < stats.size(); ++k) {
    bool rises = false;
    for (std::size_t j = k + 1; j < stats.size(); ++j) {
      if (stats[j].standard_error - stats[k].standard_error > 2.0 * stats[j].uncertainty)
        rises = true;
    }
    if (!rises) {
      chosen = k;
      plateau = true;
      break;
    }
  }
  // Report the largest error seen from the plateau on: conservative against noise in it.
  double se = stats[chosen].standard_error;
  for (std::size_t j = chosen; j < stats.size(); ++j) se = std::max(se, stats[j].standard_error);
  result.standard_error = se;
  result.blocks = stats[chosen].blocks;
  result.block_length = std::uint64_t{1} << chosen;
  const double naive = stats[0].standard_error;
  result.correlation_time = naive > 0.0 ? 0.5 * (se / naive) * (se / naive) : 0.5;
  result.converged = plateau && static_cast<double>(result.block_length) >= result.correlation_time;
  return result;
}

void DriftSeries::add(double value) {
  pending_.sum += value;
  if (++pending_.count < pending_.block_length) return;
  block_sums_.push_back(pending_.sum);
  pending_.sum = 0.0;
  pending_.count = 0;
  if (block_sums_.size() < 2 * kBlocks) return;
  // Full: pairs of blocks become one block of twice the length.
  for (std::size_t b = 0; b < kBlocks; ++b)
    block_sums_[b] = block_sums_[2 * b] + block_sums_[2 * b + 1];
  block_sums_.resize(kBlocks);
  pending_.block_length *= 2;
}

std::uint64_t DriftSeries::count() const {
  return static_cast<std::uint64_t>(block_sums_.size()) * pending_.block_length + pending_.count;
}

DriftTest DriftSeries::test() const {
  DriftTest t;
  const std::size_t n = block_sums_.size();
  t.blocks = n;
  if (n < kMinTestedBlocks) return t;
  std::vector<double> means(n);
  for (std::size_t b = 0; b < n; ++b)
    means[b] = block_sums_[b] / static_cast<double>(pending_.block_length);
  const std::size_t third = n / 3;
  auto mean_of = [&means](std::size_t from, std::size_t to) {
    double sum = 0.0;
    for (std::size_t b = from; b < to; ++b) sum += means[b];
    return sum / static_cast<double>(to - from);
  };
  t.first_third = mean_of(0, third);
  t.last_third = mean_of(n - third, n);
  t.difference = t.last_third - t.first_third;
  // The noise of a block mean from the last two thirds, where a warm-up transient has decayed:
  // residuals about a straight line (which takes out a steady drift), their variance widened by
  // (1 + ρ)/(1 − ρ) for a lag-1 correlation ρ between neighbouring blocks.
  const std::size_t from = third, m = n - third;
  const double centre = 0.5 * static_cast<double>(m - 1);
  const double mean = mean_of(from, n);
  double stt = 0.0, sty = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double u = static_cast<double>(i) - centre;
    stt += u * u;
    sty += u * (means[from + i] - mean);
  }
  const double slope = sty / stt;
  std::vector<double> residual(m);
  double sum_sq = 0.0, lag_one = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    residual[i] = means[from + i] - mean - slope * (static_cast<double>(i) - centre);
    sum_sq += residual[i] * residual[i];
    if (i > 0) lag_one += residual[i] * residual[i - 1];
  }
  const double rho = sum_sq > 0.0 ? std::clamp(lag_one / sum_sq, 0.0, 0.95) : 0.0;
  const double block_variance = sum_sq / static_cast<double>(m - 2) * (1.0 + rho) / (1.0 - rho);
  t.error = std::sqrt(2.0 * block_variance / static_cast<double>(third));
  if (t.error > 0.0)
    t.z = t.difference / t.error;
  else  // a constant series (an observable that is zero by construction) does not drift
    t.z = t.difference == 0.0
              ? 0.0
              : std::copysign(std::numeric_limits<double>::infinity(), t.difference);
  if (std::isfinite(t.difference)) t.stationary = std::abs(t.z) <= kMaxDrift;
  return t;
}

DriftTest drift_test(const std::vector<double>& series) {
  DriftSeries drift;
  for (double v : series) drift.add(v);
  return drift.test();
}

BlockEstimate block_average(const std::vector<double>& series) {
  OnlineBlocking blocking;
  blocking.merge_from_raw(series);
  BlockEstimate estimate = blocking.estimate();
  estimate.drift = drift_test(series);
  return estimate;
}

}  // namespace spinshear::engine
