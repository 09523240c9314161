#pragma once
// Cost estimates of planned runs: the engine's speed in particle-steps per second, measured on
// this machine by a short calibration run, and cost = N × steps / speed. An estimate: the
// speed depends on ν (contacts per disk), on N (cache) and on the store's writes, which the
// calibration leaves out.
#include <cstdint>
#include <string>
#include <vector>

#include "spinshear/engine/scene.hpp"
#include "spinshear/runner/campaign.hpp"

namespace spinshear::runner {

/// One calibration: the engine stepping a scene for a fixed wall-clock time.
struct RateMeasurement {
  double nu = 0;
  double box = 0;
  std::uint64_t particles = 0;
  std::uint64_t steps = 0;
  double seconds = 0;
  double particle_steps_per_second = 0;
  bool tracked_collisions = false;
};

/// Steps `scene` for about `seconds` of wall-clock time after a short untimed start, with
/// collision tracking when asked. Up to ν = 0.8 the box is capped at `max_box` to keep the set-up
/// short; denser scenes keep their own box (their placement depends on it).
RateMeasurement measure_rate(engine::Scene scene, double seconds, bool track_collisions,
                             double max_box = 60.0);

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

  /// The speed at area fraction ν: linear in ν between the measured densities, flat outside.
  double rate_at(double nu) const;
  /// Estimated wall-clock seconds of one run on one core.
  double seconds(const PlannedRun& run) const;
  double seconds(const Campaign& campaign) const;
  const std::vector<RateMeasurement>& measurements() const { return measurements_; }
  bool is_fixed() const { return fixed_; }
  /// Problems of the calibration that leave the estimate usable (e.g. a scene that failed to
  /// set up; its run will likely fail too).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  friend CostModel calibrate(const Campaign& campaign, const CalibrationOptions& options);
  std::vector<RateMeasurement> measurements_;  // sorted by ν
  bool fixed_ = false;
  std::vector<std::string> warnings_;
};

/// Measures the speed at the campaign's densities (at most options.max_densities of them, spread
/// over its range), each with the scene of that density's most expensive run.
CostModel calibrate(const Campaign& campaign, const CalibrationOptions& options = {});

}  // namespace spinshear::runner
