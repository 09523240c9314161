#pragma once
// Block averages (batch means) for correlated time series, physics.md §6.
// OnlineBlocking keeps Flyvbjerg–Petersen blocking levels in O(log n) memory, so a
// run's error bars never need its whole time series and checkpoints stay small.
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace spinshear::engine {

/// Whether a window's series drifts (physics.md §13): the mean of its last third against the
/// mean of its first third, on the block means a DriftSeries keeps.
struct DriftTest {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double first_third = kNaN, last_third = kNaN;  ///< means of the first and the last third
  double difference = kNaN;                      ///< last − first
  /// Standard error of the difference: the scatter of the block means about a straight line
  /// through the last two thirds, widened by their lag-1 correlation (an AR(1) block series).
  double error = kNaN;
  double z = kNaN;  ///< difference / error: the statistic
  std::uint64_t blocks = 0;
  /// |z| <= kMaxDrift; nullopt when the series has too few blocks to be tested.
  std::optional<bool> stationary;
};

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
  /// The window's stationarity (set by the measurement, which keeps the block series).
  DriftTest drift;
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

/// The series' block means at a resolution that halves as it grows, so that between kBlocks and
/// 2 kBlocks − 1 complete blocks cover it (the samples of an unfinished last block are left out
/// of the test): O(1) memory, like OnlineBlocking, but in time order, which a drift test needs.
class DriftSeries {
 public:
  static constexpr std::size_t kBlocks = 32;
  /// Fewer blocks than this (a window of fewer samples) are not tested.
  static constexpr std::size_t kMinTestedBlocks = 12;
  /// |z| above this is a drift: at most about 2 % of stationary windows, whose blocks are a
  /// few correlation times long (docs/analysis.md, "Stationarity").
  static constexpr double kMaxDrift = 3.0;

  void add(double value);
  DriftTest test() const;
  std::uint64_t count() const;

  /// The block being filled: with the block sums, the exact state (checkpoints copy it).
  struct Pending {
    double sum = 0.0;
    std::uint64_t count = 0;
    std::uint64_t block_length = 1;
  };
  const std::vector<double>& block_sums() const { return block_sums_; }
  const Pending& pending() const { return pending_; }
  static DriftSeries from_blocks(std::vector<double> block_sums, Pending pending) {
    DriftSeries series;
    series.block_sums_ = std::move(block_sums);
    series.pending_ = pending;
    return series;
  }

 private:
  std::vector<double> block_sums_;
  Pending pending_;
};

/// The drift test of a whole series in one call.
DriftTest drift_test(const std::vector<double>& series);

/// Block estimate of a whole series in one call.
BlockEstimate block_average(const std::vector<double>& series);

}  // namespace spinshear::engine
