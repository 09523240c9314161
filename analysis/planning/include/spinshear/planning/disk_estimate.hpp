#pragma once
// The disk a campaign will use, estimated before it runs (`spinshear plan`; docs/schema.md,
// "Disk use"). Every size is measured on this project's stores (dbstat of SQLite): collisions
// are most of it, and their number is the collision rate per disk and unit strain times N times
// the window's strain. `plan` measures the rate per state (collision_rates.hpp); a table of
// c(ν) stands where it did not. And the time the merge of those rows takes.
#include <array>
#include <cstddef>
#include <vector>

#include "spinshear/planning/collision_rates.hpp"
#include "spinshear/runner/campaign.hpp"

namespace spinshear::planning {

/// Bytes of one row or state in a run's store (dbstat, pages included). The float32 rows of
/// schema version 13 (docs/schema.md), whose pages are full as written: 55.4 B in the eighth
/// fast study's 120 stores (2.0e8 rows, ν = 0.1–0.87; version 12 took 57.4 B), 57.9 B in its
/// merged database, whose keys carry the run (up to three bytes more from run 2 on). A sample
/// keeps 23 of its 36 columns (the view derives the others): 207 B over that study's 3.3e6.
inline constexpr double kBytesPerCollision = 55.5;        ///< collision_rows (float32), a store
inline constexpr double kMergedBytesPerCollision = 58.0;  ///< the same rows, merged
/// Less a row of a run without the energy books (record.collision_books = false, the default):
/// the friction work's half of friction_overlap, 0 (schema version 15). 50.6 against 54.6 B at
/// ν = 0.8, 49.3 against 53.3 B over the demo's runs (docs/schema.md).
inline constexpr double kUnbookedBytesSaved = 4.0;
inline constexpr double kDoubleBytesPerCollision = 117.0;  ///< collision_rows_double
inline constexpr double kIndexBytesPerCollision = 19.0;    ///< the double rows' index, merged
inline constexpr double kBytesPerSample = 207.0;           ///< sample_rows (23 columns)
inline constexpr double kStateBytesPerDisk = 275.0;        ///< the final checkpoint
inline constexpr double kFrameBytesPerDisk = 40.0;         ///< a snapshot frame (5 doubles)
inline constexpr double kStoreBaseBytes = 160.0 * 1024.0;  ///< schema, summaries, g(r), profiles

/// Collisions per disk per unit strain at area fraction ν (log-linear between the measured
/// points ν = 0.1, 0.3, 0.5, 0.7, 0.8, with the end slopes beyond them), at μ = 0.3, τ̃ = 0,
/// γ̇ = 5e-3: the estimate when no state was measured (`plan --rate`). Slower dense flows collide
/// more often (ν = 0.8: about 95 at γ̇ = 1e-3).
double collisions_per_disk_per_strain(double nu);

struct DiskEstimate {
  double collisions = 0;       ///< rows, over the longest window the run may measure
  double samples = 0;          ///< rows
  double frames = 0;           ///< snapshot frames
  double run_store_bytes = 0;  ///< DIR/runs/<id>/run.sqlite when complete
  double merged_bytes = 0;     ///< what the run adds to DIR/campaign.sqlite
};

/// A run's store: a targeted window counts with its cap (the most it may measure). Its collisions
/// per disk per unit strain are its state's measured rate where `rates` has it
/// (collision_rates.hpp), else collisions_per_disk_per_strain(ν). A window without shear
/// (γ̇ = 0) has no strain: its collisions are estimated as at one strain per 1000 t_col
/// (γ̇ = 1e-3).
DiskEstimate estimate_disk(const runner::PlannedRun& run, const CollisionRates* rates = nullptr);
DiskEstimate estimate_disk(const runner::Campaign& campaign, const CollisionRates* rates = nullptr);

/// One measured point of the merge's pace: while the campaign database held `database_bytes`,
/// the merge added `bytes_per_second` of it. The estimate follows the database's size, should a
/// pace be measured to change with it.
struct MergePace {
  double database_bytes;
  double bytes_per_second;
};

/// The measured points (docs/campaigns.md, "Disk, collisions and the merge": the merges they
/// come from and how), in order of size; seconds per byte are linear between them and flat
/// beyond. The sixth fast study's merge (120 stores, a 16.7 GB database, 3 min 56 s) kept its
/// pace to the end, so both points are one pace: with kMergeSecondsPerStore, the one that gives
/// that merge and the demo's (8 stores, 67.9 MB, 1.06 s) the times they took. (The pace fell, 56 to
/// 8 MB/s, while each store merged read the whole database for its largest collision id.)
inline constexpr std::array<MergePace, 2> kMergePace = {{{0.0, 71.2e6}, {16.7e9, 71.2e6}}};

/// What a run store costs the merge beyond its bytes (opening and attaching it, its small
/// tables, its transaction) [s]: fitted with kMergePace to the two merges named there (docs/
/// campaigns.md).
inline constexpr double kMergeSecondsPerStore = 0.013;

/// The merge's seconds per byte while the database holds `database_bytes` (kMergePace).
double merge_seconds_per_byte(double database_bytes);

/// Seconds to merge `bytes` of `stores` run stores into a database that holds `database_bytes`
/// already: the per-store cost, plus the seconds per byte integrated over the sizes the database
/// passes through (exact for the piecewise-linear pace).
double merge_seconds(double bytes, std::size_t stores, double database_bytes = 0.0);

/// Seconds `spinshear merge` takes to copy `runs` into a campaign database of `database_bytes`
/// (their merged_bytes, merge_seconds): the merge phase of the ETA and the merge job's --time.
double estimate_merge_seconds(const std::vector<const runner::PlannedRun*>& runs,
                              double database_bytes = 0.0);

}  // namespace spinshear::planning
