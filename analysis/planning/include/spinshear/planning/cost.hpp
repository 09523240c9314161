#pragma once
// Cost estimates of planned runs, measured on this machine by a short calibration that runs what
// a run runs: the warm-up's plain steps, and the measurement window through the same code as a
// real run (execute_run) into a throw-away store, with the recording the campaign asks for
// (collision tracking and rows, sample rows, g(r), snapshots), so that the store's writes are in
// the speed. cost = set-up + N × warm-up steps / warm-up speed + N × window steps / window speed.
// An estimate: the speed depends on ν (contacts per disk), on N (cache) and on the flow, which the
// calibration sees only at its start.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "spinshear/engine/scene.hpp"
#include "spinshear/runner/campaign.hpp"

namespace spinshear::planning {

/// One calibration at one density.
struct RateMeasurement {
  double nu = 0;
  double box = 0;
  std::uint64_t particles = 0;
  // The warm-up: plain steps.
  std::uint64_t steps = 0;
  double seconds = 0;
  double particle_steps_per_second = 0;
  bool tracked_collisions = false;  ///< the plain steps tracked collisions (measure_rate's flag)
  // The measurement window with the run's recording, through a throw-away store; 0: not
  // measured (the window then costs what the warm-up does).
  std::uint64_t window_steps = 0;
  double window_seconds = 0;
  double window_particle_steps_per_second = 0;
  std::uint64_t window_collisions = 0, window_sample_rows = 0;  ///< rows the window stored
  std::string window_recording;  ///< e.g. "collisions, samples, g(r)", or "summary only"
  /// Placing the disks and opening the store, per disk [s] (a run pays it once).
  double setup_seconds_per_particle = 0;
};

/// Steps `scene` for about `seconds` of wall-clock time after a short untimed start, with
/// collision tracking when asked. Up to ν = 0.8 the box is capped at `max_box` to keep the set-up
/// short; denser scenes keep their own box (their placement depends on it).
RateMeasurement measure_rate(engine::Scene scene, double seconds, bool track_collisions,
                             double max_box = 60.0);

/// What calibrate measures for one run: the warm-up's plain steps for half of `seconds`, then the
/// window as the run records it (execute_run into a throw-away store under the system's
/// temporary folder, removed afterwards) for the other half. The box is capped as measure_rate
/// caps it; a run that starts from an initial state keeps the state's box.
RateMeasurement measure_run(const schema::RunSpec& spec, double seconds, double max_box = 60.0);

struct CalibrationOptions {
  double seconds = 0.5;           ///< total wall-clock budget of the calibration
  std::size_t max_densities = 6;  ///< distinct ν measured; the others are interpolated
  double max_box = 60.0;          ///< [a]: calibration boxes are capped at this size
};

class CostModel {
 public:
  /// A model from measurements (at least one).
  explicit CostModel(std::vector<RateMeasurement> measurements);
  /// A fixed speed, e.g. a cluster node's known rate.
  static CostModel fixed(double particle_steps_per_second);

  /// The warm-up's speed at area fraction ν: linear in ν between the measured densities, flat
  /// outside.
  double rate_at(double nu) const;
  /// The window's speed (with the run's recording), interpolated the same way.
  double window_rate_at(double nu) const;
  /// The set-up per disk [s], interpolated the same way.
  double setup_seconds_per_particle_at(double nu) const;
  /// Estimated wall-clock seconds of one run on one core.
  double seconds(const runner::PlannedRun& run) const;
  double seconds(const runner::Campaign& campaign) const;
  const std::vector<RateMeasurement>& measurements() const { return measurements_; }
  bool is_fixed() const { return fixed_; }
  /// Problems of the calibration that leave the estimate usable (e.g. a scene that failed to
  /// set up; its run will likely fail too).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  friend CostModel calibrate(const runner::Campaign& campaign, const CalibrationOptions& options);
  double interpolate(double nu, double (*value)(const RateMeasurement&)) const;
  std::vector<RateMeasurement> measurements_;  // sorted by ν
  bool fixed_ = false;
  std::vector<std::string> warnings_;
};

/// Measures the speeds at the campaign's densities (at most options.max_densities of them,
/// spread over its range), each with measure_run on that density's most expensive run.
CostModel calibrate(const runner::Campaign& campaign, const CalibrationOptions& options = {});

/// The runs, particle-steps and estimated seconds of one grid block of a plan.
struct GridTotals {
  std::size_t runs = 0;
  double particle_steps = 0, seconds = 0;
};
/// The plan's totals per grid block, by the block's name (`spinshear plan`'s grid table).
std::map<std::string, GridTotals> totals_by_grid(const runner::Campaign& campaign,
                                                 const CostModel& cost);

/// warmup_strain = "auto" (physics.md §13): the plan counts each such run with its first
/// window's warm-up; every window that drifts adds its own length, up to the cap.
struct AutoWarmupBound {
  std::size_t runs = 0;
  double extra_particle_steps = 0, extra_seconds = 0;  ///< at most, if every window drifted
};
AutoWarmupBound auto_warmup_bound(const runner::Campaign& campaign, const CostModel& cost);

}  // namespace spinshear::planning
