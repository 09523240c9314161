#pragma once
// Block averages (batch means) for correlated time series, physics.md §6.
// OnlineBlocking keeps Flyvbjerg–Petersen blocking levels in O(log n) memory, so a
// run's error bars never need its whole time series and checkpoints stay small.
#include <cstdint>
#include <vector>

namespace spinshear::engine {

struct BlockEstimate {
  double mean = 0.0;
  double standard_error = 0.0;     ///< standard error of the mean at the chosen block length
  std::uint64_t samples = 0;       ///< number of samples in the series
  std::uint64_t blocks = 0;        ///< number of blocks at the chosen level
  std::uint64_t block_length = 1;  ///< samples per block at the chosen level
  /// Integrated correlation time in samples, (stderr / naive stderr)² / 2.
  double correlation_time = 0.0;
  /// True when a plateau was found with at least kMinBlocks blocks, i.e. the block length
  /// is longer than the correlation time; false means the window is too short.
  bool converged = false;
};

class OnlineBlocking {
 public:
  static constexpr std::uint64_t kMinBlocks = 16;

  void add(double value);
  void merge_from_raw(const std::vector<double>& series);
  BlockEstimate estimate() const;
  std::uint64_t count() const { return levels_.empty() ? 0 : levels_[0].count; }

  /// Sums of the block means at one level (block length 2^k) and the half-filled block.
  struct Level {
    double sum = 0.0, sum_sq = 0.0;
    std::uint64_t count = 0;
    double pending = 0.0;
    bool has_pending = false;
  };
  /// The blocking levels: the exact state (checkpoints copy it).
  const std::vector<Level>& levels() const { return levels_; }
  static OnlineBlocking from_levels(std::vector<Level> levels) {
    OnlineBlocking blocking;
    blocking.levels_ = std::move(levels);
    return blocking;
  }

 private:
  std::vector<Level> levels_;
};

/// Block estimate of a whole series in one call.
BlockEstimate block_average(const std::vector<double>& series);

}  // namespace spinshear::engine
