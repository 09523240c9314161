#pragma once
// The per-run sums behind the collision statistics of physics.md §7–8 (docs/schema.md,
// "collision_sums"): per ϑ bin, per time block, the β histogram of each bin and P(n_int) per
// block. The store computes them once when a run completes (in the pass that writes its other
// collision aggregates) for the binning the analysis uses by default, and keeps them in the
// tables collision_sums, collision_angle_sums, collision_block_sums, collision_block_interference
// and collision_roughness_cells; the analysis reads them back, or for another binning (and for
// stores without them) sums the rows again, with the same arithmetic in the same order, so that
// both give the same bits. The binning lives here, below the analysis, because both sides use it.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

/// The binning the sums are stored for: what `tables`, `fit` and `report` use by default.
inline constexpr std::size_t kStoredThetaBins = 30;   ///< equal bins of ϑ over [0, π/2]
inline constexpr std::size_t kStoredTimeBlocks = 16;  ///< equal spans of first_step per run

/// Sums of one impact-angle bin of one run (or of pooled runs): enough to pool runs exactly.
struct AngleBinSums {
  std::uint64_t angle_count = 0;  ///< collisions with a defined ϑ in the bin (any completeness)
  std::uint64_t roughness_count = 0;  ///< of those, complete ones with ξ_t ≠ 0 (β defined)
  double roughness_mean = 0.0;        ///< mean of β over roughness_count
  double roughness_m2 = 0.0;          ///< Σ (β − mean)² over roughness_count
};

/// Sums of one ϑ bin in one time block of a run: what the block errors and the robust
/// estimators of physics.md §8 need, and enough to pool exactly.
struct BlockBinSums {
  std::uint64_t angle_count = 0;      ///< collisions with ϑ in the bin
  std::uint64_t roughness_count = 0;  ///< of those, with β defined
  double roughness_sum = 0.0;         ///< Σ β
  double slip_product = 0.0;          ///< Σ ξ̌_t ξ_t over the collisions with β
  double slip_squared = 0.0;          ///< Σ ξ_t² over the collisions with β
};

/// One time block of a run's collisions (by first_step): its bins and its n_int histogram.
struct CollisionBlock {
  std::vector<BlockBinSums> bins;                      ///< the run's ϑ bins
  std::map<std::int64_t, std::uint64_t> interference;  ///< n_int → collisions (all rows)
};

/// Cells of the per-bin histogram of β that gives the median: width 1/200 over [−2, 2], plus
/// one cell below and one above.
inline constexpr std::size_t kRoughnessCells = 800;
inline constexpr double kRoughnessCellWidth = 0.005;
inline constexpr double kRoughnessCellLow = -2.0;

/// What a run's collisions hold (physics.md §7), reduced per run.
struct RunCollisions {
  std::uint64_t total = 0;               ///< rows
  std::uint64_t undefined_angle = 0;     ///< pre_xi_n ≤ 0: ϑ undefined (theta IS NULL)
  std::uint64_t incomplete = 0;          ///< the window ended first: no post state, no β
  std::vector<AngleBinSums> angle_bins;  ///< equal bins over [0, π/2]
  std::map<std::int64_t, std::uint64_t> interference;  ///< n_int → collisions
  /// The window cut into equal spans of first_step: the units of the block (jackknife) errors,
  /// since collisions are not independent in dense flows.
  std::vector<CollisionBlock> blocks;
  /// Per ϑ bin, counts of β in kRoughnessCells + 2 cells (below, the cells, above): the median.
  std::vector<std::vector<std::uint64_t>> roughness_histogram;
};

/// Sums a run's collisions, given in engine order (collision_id), into RunCollisions. ϑ ∈
/// [0, π/2] goes to bin floor(ϑ / w), w = (π/2)/bins (ϑ = π/2 into the last); a collision to
/// block floor((first_step − min) · blocks / span) of the run's first_step range. The β variance
/// of a bin takes two passes over its values (the mean first), so it does not cancel.
class RunCollisionsBuilder {
 public:
  /// Throws std::invalid_argument for zero bins or blocks.
  RunCollisionsBuilder(std::int64_t run, std::size_t theta_bins, std::size_t time_blocks,
                       const CollisionRange& range);
  void add(const StoredCollision& row);
  RunCollisions finish();

  /// The same in two halves, for rows summed before the span of their first_step is known (a
  /// run's writer, as it binds them), with the same arithmetic in the same order: the ϑ bin of
  /// a row (−1 where ϑ is undefined; throws std::runtime_error below 0), ...
  std::int64_t bin_of(double theta) const;
  /// ... what does not depend on the time blocks, as the rows come, ...
  void add_unblocked(std::int64_t bin, bool complete, double pre_xi_t, double post_xi_t);
  /// ... and, once the span is set (the constructor's range is then ignored), each row's
  /// block sums, in the same order.
  void set_span(const CollisionRange& range);
  void add_to_block(std::int64_t first_step, std::int64_t interference, std::int64_t bin,
                    bool complete, double pre_xi_t, double post_xi_t);

 private:
  std::int64_t run_;
  double scale_;
  std::int64_t last_bin_, blocks_, first_, span_;
  static constexpr std::int64_t kCountedInterference = 64;
  RunCollisions c_;
  std::vector<std::vector<double>> betas_;
  std::vector<std::uint64_t> interference_counts_;  ///< [block][n_int < 64]
};

/// The sums of one run from its rows (one pass, CollisionCursor): any binning, any store.
RunCollisions sum_collision_rows(Store& store, std::int64_t run, std::size_t theta_bins,
                                 std::size_t time_blocks);

/// The sums of one run as stored when it completed, if the store holds them for exactly this
/// binning; nullopt otherwise (another binning, a store of schema version 10 or older, a run
/// that did not complete).
std::optional<RunCollisions> stored_collision_sums(Store& store, std::int64_t run,
                                                   std::size_t theta_bins, std::size_t time_blocks);

/// The tables that hold the sums (each with a column `run`): what a grown run deletes.
inline constexpr const char* kCollisionSumTables[] = {
    "collision_sums", "collision_angle_sums", "collision_block_sums",
    "collision_block_interference", "collision_roughness_cells"};

/// Replaces the run's stored sums by `sums` (computed for kStoredThetaBins, kStoredTimeBlocks).
void write_collision_sums(Store& store, std::int64_t run, const RunCollisions& sums);

}  // namespace spinshear::schema
