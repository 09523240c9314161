#pragma once
// The memory a scene needs, estimated before anything is allocated, and the limit it is held to
// (the machine's memory, or --max-memory / a campaign's max_memory). Sizes print with
// memory_text (schema/numbers.hpp).
#include <string_view>

#include "spinshear/engine/particles.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::schema {

/// What a scene needs in memory, estimated before anything is allocated (N from ν and L as a
/// double, so that L = 1e308 gives N = inf and not an overflow).
struct MemoryEstimate {
  double particles = 0;  ///< ν L² / (π a²)
  double bytes = 0;
  /// The parts that grow with an input: the disks and their neighbour lists (ν L²), the cell
  /// lists (L²), the velocity profile's bins (L / profile_bin_width) and g(r)'s bins
  /// (gr_range / gr_bin_width, the engine's histogram whether it is recorded or not).
  double disk_bytes = 0, area_bytes = 0, profile_bytes = 0, gr_bytes = 0;
};
/// Measured on the engine (peak RSS of simulate --db at L = 800 and 1600, ν = 0.1 and 0.7):
/// about 80 B per disk and 12 B per a² of box for the engine, plus 510 B per disk while a
/// store takes checkpoints, plus the profile bins; rounded up.
inline constexpr double kBytesPerDisk = 600.0;
inline constexpr double kBytesPerArea = 12.0;  ///< per a² of box (the cell lists)
inline constexpr double kBytesPerProfileBin = 64.0;
/// A g(r) bin: its count, its g, its r and g in the summary, the checkpoint's copy and its row.
inline constexpr double kBytesPerGrBin = 64.0;
/// An imported data file is held as its bytes, its lines and their values while it is read.
inline constexpr double kImportBytesPerFileByte = 4.0;
inline constexpr double kBaseBytes = 32.0 * 1024 * 1024;
/// A run that records its collisions in single precision sums them as it writes them, for up
/// to 2^20 rows (schema::RunWriter, RunningCollisionAggregates): 24 B a row kept for the time
/// blocks and, for each defined β, its value three times (the ϑ bin's, roughness_by_angle's and
/// the run's medians): at most 48 MiB.
inline constexpr double kWrittenCollisionBytes = 48.0 * 1024 * 1024;
/// The most bins a g(r) or a profile may have, whatever the memory (10^9: gigabytes).
inline constexpr double kMaxBins = 1e9;
/// `gr_bins` = gr_range / gr_bin_width (0: none).
/// `mean_square_radius` = <r²> of the disks (N = ν L² / (π <r²>)).
MemoryEstimate estimate_memory(double nu, double box, double profile_bin_width,
                               double gr_bins = 0.0,
                               double mean_square_radius = engine::kRadius * engine::kRadius);

/// The machine's memory (MemTotal of /proc/meminfo) in bytes; 0 when it cannot be read.
double machine_memory_bytes();
/// A size as given to --max-memory: a number of bytes with an optional K, M, G or T (powers of
/// 1024). Throws engine::SceneError with key "max_memory".
double parse_memory_size(std::string_view text);

}  // namespace spinshear::schema
