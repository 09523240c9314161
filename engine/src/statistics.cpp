#include "spinshear/engine/statistics.hpp"

#include <algorithm>
#include <cmath>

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

BlockEstimate block_average(const std::vector<double>& series) {
  OnlineBlocking blocking;
  blocking.merge_from_raw(series);
  return blocking.estimate();
}

}  // namespace spinshear::engine
