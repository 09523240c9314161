#pragma once
// The collision rates of a campaign's states, measured before it runs (`spinshear plan`; docs/
// campaigns.md, "Disk"): collisions per disk per unit strain depend on ν, μ, e, the torque and,
// in dense flows, on γ̇ itself (ν = 0.8, L = 30: 95 at γ̇ = 1e-3, 39 at 5e-3), so no one table
// fits every campaign. Each state that records collisions gets a short throw-away run of its own
// in a small box: the disk estimate and the forecast of collisions follow what it counts.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "spinshear/runner/campaign.hpp"

namespace spinshear::planning {

/// How a state's rate is measured.
struct CollisionCalibration {
  double warmup_strain = 4.0;  ///< before the count: the flow forgets its placement
  /// And at least this / ν: a dilute flow takes longer (ν = 0.1, L = 79: 0.6, 1.5 and 1.87
  /// collisions per disk and strain after warm-ups of 4, 12 and 30; its steady runs, 1.8).
  double dilute_warmup = 2.0;
  double window_strain = 2.0;  ///< the count's window
  double min_box = 30.0;       ///< [a]: the box is the run's own, capped at the larger of this
  double min_particles = 200;  ///< and the box that holds this many disks
  std::size_t threads = 0;     ///< states measured at once; 0: the available cores
};

/// One measured state.
struct CollisionRateMeasurement {
  double nu = 0, mu = 0, restitution = 1, gamma_dot = 0, tau = 0, tau_scaled = 0;
  double box = 0;
  std::uint64_t particles = 0;
  double warmup_strain = 0, window_strain = 0;  ///< as measured
  std::uint64_t collisions = 0;                 ///< completed in the window
  double per_disk_per_strain = 0;               ///< collisions / (N × window strain)
  double seconds = 0;                           ///< wall clock of the measurement
};

/// The rates of a campaign's states: per state without its torque (ν, μ, e, γ̇, Δt, the laws,
/// ...), the measurements at its smallest and largest torque, linear in τ̃ between.
class CollisionRates {
 public:
  /// The measured rate of `run`'s state; false when it was not measured (no collisions recorded,
  /// no shear, a run from an initial state).
  bool covers(const runner::PlannedRun& run) const;
  /// Collisions per disk per unit strain of `run` (covers(run) must hold).
  double per_disk_per_strain(const runner::PlannedRun& run) const;
  const std::vector<CollisionRateMeasurement>& measurements() const { return measurements_; }
  /// A measurement of the state `key` (collision_state_key) at its torque.
  void add(const std::string& key, const CollisionRateMeasurement& m);
  double seconds = 0;  ///< wall clock of all the measurements
  /// The states whose throw-away run failed (their runs keep the table's rate).
  std::vector<std::string> warnings;

 private:
  std::vector<CollisionRateMeasurement> measurements_;
  /// The state's key → indices into measurements_, by τ̃.
  std::map<std::string, std::map<double, std::size_t>> by_state_;
};

/// The state of `run` without its torque, box, windows, seed and recording: the runs that share
/// it share a collision rate but for the torque's part.
std::string collision_state_key(const runner::PlannedRun& run);

/// The box a state's rate is measured in (CollisionCalibration's min_box and min_particles; a
/// denser state than ν = 0.8 keeps its own, as its placement depends on it).
double collision_calibration_box(const runner::PlannedRun& run, const CollisionCalibration& c);

/// Measures `run`'s state: its scene in the calibration box, warm-up, then the counted window.
CollisionRateMeasurement measure_collision_rate(const runner::PlannedRun& run,
                                                const CollisionCalibration& c);

/// Measures every state of `campaign` that records collisions under shear, at its smallest and
/// largest torque, on `c.threads` threads; `progress(done, total)` after each.
CollisionRates measure_collision_rates(
    const runner::Campaign& campaign, const CollisionCalibration& c = {},
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace spinshear::planning
