#pragma once
// The disk a campaign will use, estimated before it runs (`spinshear plan`; docs/schema.md,
// "Disk use"). Every size is measured on this project's stores (dbstat of SQLite): collisions
// are most of it, and their number is the collision rate per disk and unit strain times N times
// the window's strain. The rate is measured too (μ = 0.3, τ̃ = 0, e = 1); μ and τ̃ change it by
// about 10 %.
#include <vector>

#include "spinshear/runner/campaign.hpp"

namespace spinshear::planning {

/// Bytes of one row or state in a run's store (dbstat, pages included).
inline constexpr double kBytesPerCollision = 67.0;         ///< collision_rows (float32)
inline constexpr double kDoubleBytesPerCollision = 117.0;  ///< collision_rows_double
inline constexpr double kIndexBytesPerCollision = 19.0;    ///< the double rows' index, merged
inline constexpr double kBytesPerSample = 330.0;           ///< samples table (36 columns)
inline constexpr double kStateBytesPerDisk = 275.0;        ///< the final checkpoint
inline constexpr double kFrameBytesPerDisk = 40.0;         ///< a snapshot frame (5 doubles)
inline constexpr double kStoreBaseBytes = 160.0 * 1024.0;  ///< schema, summaries, g(r), profiles

/// Collisions per disk per unit strain at area fraction ν (log-linear between the measured
/// points ν = 0.1, 0.3, 0.5, 0.7, 0.8, with the end slopes beyond them).
double collisions_per_disk_per_strain(double nu);

struct DiskEstimate {
  double collisions = 0;       ///< rows, over the longest window the run may measure
  double samples = 0;          ///< rows
  double frames = 0;           ///< snapshot frames
  double run_store_bytes = 0;  ///< DIR/runs/<id>/run.sqlite when complete
  double merged_bytes = 0;     ///< what the run adds to DIR/campaign.sqlite
};

/// A run's store: a targeted window counts with its cap (the most it may measure). A window
/// without shear (γ̇ = 0) has no strain: its collisions are estimated as at one strain per
/// 1000 t_col (γ̇ = 1e-3).
DiskEstimate estimate_disk(const runner::PlannedRun& run);
DiskEstimate estimate_disk(const runner::Campaign& campaign);

/// The merge's wall-clock speed in bytes of the campaign database per second. Measured
/// (docs/schema.md, "What samples, records, merges and reads cost"): 10 run stores of 1.9e6
/// single rows in 12.4 s and one of 3.9e6 double rows in 69 s on the shared machine, 10 and 7.8
/// MB/s; the merge writes its database twice (WAL, then the file) and the disk sets its pace.
inline constexpr double kMergeBytesPerSecond = 7.8e6;

/// Seconds `spinshear merge` takes to copy `runs` into the campaign database (their
/// merged_bytes at kMergeBytesPerSecond): the merge phase of the ETA and the merge job's --time.
double estimate_merge_seconds(const std::vector<const runner::PlannedRun*>& runs);

}  // namespace spinshear::planning
