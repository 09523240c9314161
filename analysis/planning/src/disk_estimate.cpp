#include "spinshear/planning/disk_estimate.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace spinshear::planning {

using runner::Campaign;
using runner::PlannedRun;

namespace {
// (ν, collisions per disk per unit strain): simulate --record collisions, L = 30-60, γ̇ = 2e-3
// (ν = 0.1) and 5e-3, μ = 0.3, τ̃ = 0, strain 10-30 after a warm-up of 5.
constexpr std::array<std::pair<double, double>, 5> kMeasuredRates = {
    {{0.1, 1.14}, {0.3, 2.60}, {0.5, 5.46}, {0.7, 17.2}, {0.8, 39.3}}};
}  // namespace

double collisions_per_disk_per_strain(double nu) {
  std::size_t upper = 1;
  while (upper + 1 < kMeasuredRates.size() && nu > kMeasuredRates[upper].first) ++upper;
  const auto [nu0, rate0] = kMeasuredRates[upper - 1];
  const auto [nu1, rate1] = kMeasuredRates[upper];
  const double slope = (std::log(rate1) - std::log(rate0)) / (nu1 - nu0);
  return rate0 * std::exp(slope * (nu - nu0));
}

DiskEstimate estimate_disk(const PlannedRun& run, const CollisionRates* rates) {
  const schema::RunSpec& spec = run.spec;
  const double n = static_cast<double>(run.particle_count());
  const double window = static_cast<double>(spec.target.active() ? spec.target.max_measure_steps
                                                                 : spec.protocol.measure_steps);
  const double rate = spec.scene.gamma_dot > 0.0 ? spec.scene.gamma_dot : 1e-3;
  const double strain = window * spec.scene.dt * rate;
  DiskEstimate e;
  if (spec.record.collisions)
    e.collisions =
        (rates != nullptr && rates->covers(run) ? rates->per_disk_per_strain(run)
                                                : collisions_per_disk_per_strain(spec.scene.nu)) *
        n * strain;
  if (spec.record.samples) e.samples = window / static_cast<double>(spec.protocol.sample_interval);
  e.frames = 1.0;  // the final state
  if (spec.snapshot_every > 0)
    e.frames += std::floor(static_cast<double>(spec.protocol.warmup_steps) + window) /
                static_cast<double>(spec.snapshot_every);
  const bool full = spec.record.collisions_in_double;
  const double row =
      full ? kDoubleBytesPerCollision
           : kBytesPerCollision - (spec.record.collision_books ? 0.0 : kUnbookedBytesSaved);
  const double rows =
      row * e.collisions + kBytesPerSample * e.samples + kFrameBytesPerDisk * n * e.frames;
  e.run_store_bytes = kStoreBaseBytes + rows + kStateBytesPerDisk * n;
  e.merged_bytes =
      rows + (full ? kIndexBytesPerCollision : kMergedBytesPerCollision - kBytesPerCollision) *
                 e.collisions;
  return e;
}

DiskEstimate estimate_disk(const Campaign& campaign, const CollisionRates* rates) {
  DiskEstimate total;
  for (const PlannedRun& run : campaign.runs) {
    const DiskEstimate e = estimate_disk(run, rates);
    total.collisions += e.collisions;
    total.samples += e.samples;
    total.frames += e.frames;
    total.run_store_bytes += e.run_store_bytes;
    total.merged_bytes += e.merged_bytes;
  }
  return total;
}

double merge_seconds_per_byte(double database_bytes) {
  const auto& p = kMergePace;
  if (!(database_bytes > p.front().database_bytes)) return 1.0 / p.front().bytes_per_second;
  for (std::size_t k = 0; k + 1 < p.size(); ++k)
    if (database_bytes < p[k + 1].database_bytes) {
      const double f =
          (database_bytes - p[k].database_bytes) / (p[k + 1].database_bytes - p[k].database_bytes);
      return (1.0 - f) / p[k].bytes_per_second + f / p[k + 1].bytes_per_second;
    }
  return 1.0 / p.back().bytes_per_second;
}

double merge_seconds(double bytes, std::size_t stores, double database_bytes) {
  double seconds = static_cast<double>(stores) * kMergeSecondsPerStore;
  if (!(bytes > 0.0)) return seconds;
  // The trapezoid rule between the measured points the sizes pass: exact, the pace being linear
  // there.
  const double end = database_bytes + bytes;
  double from = database_bytes;
  auto add = [&](double to) {
    seconds += 0.5 * (to - from) * (merge_seconds_per_byte(from) + merge_seconds_per_byte(to));
    from = to;
  };
  for (const MergePace& point : kMergePace)
    if (point.database_bytes > from && point.database_bytes < end) add(point.database_bytes);
  add(end);
  return seconds;
}

double estimate_merge_seconds(const std::vector<const runner::PlannedRun*>& runs,
                              double database_bytes) {
  double bytes = 0;
  for (const runner::PlannedRun* run : runs) bytes += estimate_disk(*run).merged_bytes;
  return merge_seconds(bytes, runs.size(), database_bytes);
}

}  // namespace spinshear::planning
