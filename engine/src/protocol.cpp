#include "spinshear/engine/protocol.hpp"

#include <algorithm>
#include <cmath>

namespace spinshear::engine {

std::uint64_t steps_for(double strain, double time, const Scene& scene, const char* what) {
  if (time >= 0.0) {
    if (!std::isfinite(time)) throw SceneError(what, std::string(what) + " time must be finite");
    return static_cast<std::uint64_t>(std::llround(time / scene.dt));
  }
  if (strain >= 0.0) {
    if (!std::isfinite(strain))
      throw SceneError(what, std::string(what) + " strain must be finite");
    if (scene.gamma_dot <= 0.0)
      throw SceneError(
          what,
          std::string(what) + " is given as a strain but gamma_dot = 0: give it as a time instead");
    return static_cast<std::uint64_t>(std::llround(strain / (scene.gamma_dot * scene.dt)));
  }
  throw SceneError(what, std::string(what) + " window needs a strain or a time >= 0");
}

namespace {
void check_stable(const Sample& sample, const Simulation& simulation, const RunProtocol& protocol) {
  bool finite = std::isfinite(sample.max_overlap);
  for (double v : sample.values) finite = finite && std::isfinite(v);
  if (finite && !(sample.max_overlap > protocol.overlap_limit)) return;
  // Numbers as printf's %g: ParameterSpec::number, the engine's one formatter.
  auto number = [](double value) { return ParameterSpec::number(value, 6); };
  std::string message = "the run became unstable at step " + std::to_string(sample.step);
  if (!finite)
    message += ": a non-finite value appeared";
  else
    message += ": an overlap of " + number(sample.max_overlap) + " a exceeds the limit of " +
               number(protocol.overlap_limit) + " a";
  throw InstabilityError(message + " (dt = " + number(simulation.scene().dt) +
                         " t_col; use a smaller dt)");
}
}  // namespace

bool run_protocol(Simulation& sim, Measurement& measurement, const RunProtocol& protocol,
                  const RunHooks& hooks) {
  if (protocol.sample_interval == 0) throw std::invalid_argument("sample_interval must be >= 1");
  const std::uint64_t window_start = protocol.warmup_steps;
  const std::uint64_t end = protocol.total_steps();
  std::uint64_t last_progress = sim.step_count();
  auto progress = [&](std::uint64_t step, bool force) {
    if (hooks.on_progress && (force || step - last_progress >= hooks.progress_interval)) {
      hooks.on_progress(step);
      last_progress = step;
    }
  };
  auto in_window = [&](std::uint64_t step) { return step >= window_start && step < end; };
  if (hooks.collisions != nullptr && in_window(sim.step_count()) && !sim.tracking())
    sim.start_tracking(hooks.collisions);

  while (sim.step_count() < end) {
    const std::uint64_t step = sim.step_count();
    // Advance to the next sample point (or window boundary); the last step of each chunk is
    // measured, which also checks stability during the warm-up.
    const std::uint64_t boundary = step < window_start ? window_start : end;
    const std::uint64_t phase = step < window_start ? step : step - window_start;
    std::uint64_t chunk = protocol.sample_interval - phase % protocol.sample_interval;
    chunk = std::min(chunk, boundary - step);
    sim.advance(chunk - 1);
    const std::uint64_t now = step + chunk;
    const bool window_sample =
        now > window_start && (now - window_start) % protocol.sample_interval == 0;
    // The warm-up's samples only check stability: they skip the structure.
    const Sample sample =
        take_sample(sim, sim.advance_measured(),
                    window_sample ? SampleParts::all : SampleParts::without_structure);
    check_stable(sample, sim, protocol);
    if (window_sample) {
      measurement.add(sample, sim);
      if (protocol.gr_interval > 0 && measurement.samples() % protocol.gr_interval == 0)
        measurement.add_pair_distribution(sim);
      if (hooks.on_sample) hooks.on_sample(sample);
    }
    if (now == window_start && hooks.collisions != nullptr) sim.start_tracking(hooks.collisions);
    progress(now, now == end);
    if (now < end && hooks.should_pause && hooks.should_pause(now)) return false;
  }
  if (hooks.end_tracking && sim.tracking()) sim.stop_tracking();
  return true;
}

}  // namespace spinshear::engine
