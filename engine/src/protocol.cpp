#include "spinshear/engine/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "sample_worker.hpp"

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
// The disks from which a sample's structure is worth handing to a thread of its own.
constexpr std::size_t kStructureBesideFrom = 2048;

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

  // A window sample's structure (ψ6 and, every gr_interval samples, g(r)) is computed on a
  // thread beside the steps, from a copy of the positions, when the engine steps on one thread,
  // there is a second CPU and the disks are enough to pay for the hand-over (a wake-up of the
  // thread per sample: at 917 disks it saved 2.5 % of the wall time for 4 % more processor
  // time); the steps to the next sample hide it (docs/engine.md, "What a sample costs"). The
  // sample is completed at the next one, or before the protocol pauses or returns: its values,
  // g(r) and on_sample. Its profiles are added at once, from the state they describe. The same
  // operations in the same order as in line: the same bits.
  struct PendingSample {
    bool active = false, pair_distribution = false;
    Sample sample;
    Particles state;  // positions (and radii) by id
    LeesEdwardsBox box;
    double offset = 0;
    std::uint64_t step = 0;
    VectorPath path = VectorPath::baseline;
    BondOrder order;
    Measurement::PairCounts pairs;
  };
  using StructureThread = RunProtocol::StructureThread;
  const bool beside =
      protocol.structure_thread == StructureThread::beside ||
      (protocol.structure_thread == StructureThread::automatic && sim.threads() == 1 &&
       usable_cpus() > 1 && sim.size() >= kStructureBesideFrom);
  PendingSample pending;
  std::optional<SampleWorker> worker;  // after `pending`: it is joined before that goes
  if (beside) worker.emplace();
  auto finish_pending = [&] {
    if (!pending.active) return;
    pending.active = false;
    worker->wait();
    set_structure(pending.sample, pending.order);
    check_stable(pending.sample, sim, protocol);
    measurement.add_values(pending.sample);
    if (pending.pair_distribution) measurement.add_pair_counts(pending.pairs);
    if (hooks.on_sample) hooks.on_sample(pending.sample);
  };
  auto start_pending = [&](const Sample& sample) {
    const Particles& p = sim.particles();
    measurement.add_profile(p);
    pending.active = true;
    pending.sample = sample;
    pending.pair_distribution =
        protocol.gr_interval > 0 && (measurement.samples() + 1) % protocol.gr_interval == 0;
    pending.state.x.assign(p.x.begin(), p.x.end());
    pending.state.y.assign(p.y.begin(), p.y.end());
    pending.state.radius.assign(p.radius.begin(), p.radius.end());
    pending.box = sim.box();
    pending.offset = sim.offset();
    pending.step = sim.step_count();
    pending.path = sim.vector_path();
    worker->start([&pending, &measurement] {
      pending.order = bond_order(pending.state, pending.box, pending.offset, pending.path);
      if (pending.pair_distribution)
        pending.pairs = measurement.count_pairs(pending.state, pending.box, pending.offset,
                                                pending.step, pending.path);
    });
  };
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
                    window_sample && !beside ? SampleParts::all : SampleParts::without_structure);
    check_stable(sample, sim, protocol);
    if (window_sample && beside) {
      finish_pending();
      start_pending(sample);
    } else if (window_sample) {
      measurement.add(sample, sim);
      if (protocol.gr_interval > 0 && measurement.samples() % protocol.gr_interval == 0)
        measurement.add_pair_distribution(sim);
      if (hooks.on_sample) hooks.on_sample(sample);
    }
    if (now == window_start && hooks.collisions != nullptr) sim.start_tracking(hooks.collisions);
    progress(now, now == end);
    if (now < end && hooks.should_pause && hooks.should_pause(now)) {
      finish_pending();
      return false;
    }
  }
  finish_pending();
  if (hooks.end_tracking && sim.tracking()) sim.stop_tracking();
  return true;
}

}  // namespace spinshear::engine
