#pragma once
// A run's protocol: warm-up, then a measurement window sampled at a fixed step interval.
// The phase derives from the integer step, so a restored simulation resumes exactly.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine {

struct RunProtocol {
  std::uint64_t warmup_steps = 0;
  std::uint64_t measure_steps = 0;
  std::uint64_t sample_interval = 50;  ///< steps between samples
  std::uint64_t gr_interval = 10;      ///< samples between g(r) evaluations (0: no g(r))
  double overlap_limit = 0.25;         ///< [a]: a larger overlap means Δt is too large
  /// Where a window sample's structure (ψ6, g(r)) is computed: on a thread beside the steps
  /// (the same results bit for bit), or in line on the engine's thread. automatic: beside when
  /// the engine steps on one thread, the machine has a second core and the scene has 2048
  /// disks or more.
  enum class StructureThread { automatic, beside, in_line };
  StructureThread structure_thread = StructureThread::automatic;
  std::uint64_t total_steps() const { return warmup_steps + measure_steps; }
};

/// Converts windows given as strain (γ̇ > 0) or time into steps; throws SceneError naming
/// the option when neither fits.
std::uint64_t steps_for(double strain, double time, const Scene& scene, const char* what);

struct RunHooks {
  /// Each sample of the window, after it was added to the measurement.
  std::function<void(const Sample&)> on_sample;
  /// Called at least every `progress_interval` steps with the current step.
  std::function<void(std::uint64_t step)> on_progress;
  std::uint64_t progress_interval = 10000;
  /// Called at the start of the window and at its end: collision tracking on and off.
  CollisionSink* collisions = nullptr;
  /// Called after each sample; returning true stops the run there (to checkpoint or quit).
  std::function<bool(std::uint64_t step)> should_pause;
  /// false: collision tracking stays on at the end of the window, so that the caller can save
  /// the state with its open collisions (to extend the window later) before it ends tracking.
  bool end_tracking = true;
};

/// Runs (or resumes) the protocol until its end or until should_pause says so. Returns true
/// when the protocol is complete.
bool run_protocol(Simulation& simulation, Measurement& measurement, const RunProtocol& protocol,
                  const RunHooks& hooks = {});

}  // namespace spinshear::engine
