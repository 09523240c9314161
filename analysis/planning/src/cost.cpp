#include "spinshear/planning/cost.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>

#include "spinshear/engine/simulation.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/runner/run_one.hpp"
#include "spinshear/runner/start_simulation.hpp"

namespace spinshear::planning {

using runner::Campaign;
using runner::execute_run;
using runner::ExecuteOptions;
using runner::PlannedRun;
using runner::RunResult;
using runner::start_simulation;

namespace {
constexpr double kSmallBoxDensity = 0.8;
constexpr double kMinParticles = 500.0;

class DiscardingSink : public engine::CollisionSink {
 public:
  void on_collision(const engine::CollisionRecord&) override { ++count_; }

 private:
  std::uint64_t count_ = 0;
};

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A folder of its own under the system's temporary folder, removed with everything in it.
class ScratchFolder {
 public:
  ScratchFolder() {
    static std::atomic<unsigned> counter{0};
    path_ =
        std::filesystem::temp_directory_path() /
        ("spinshear-calibration-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::string recording_text(const schema::RunSpec& spec) {
  std::string text;
  auto add = [&text](bool on, const char* what) {
    if (on) text += (text.empty() ? "" : ", ") + std::string(what);
  };
  add(spec.record.collisions, "collisions");
  add(spec.record.samples, "samples");
  add(spec.record.pair_distribution, "g(r)");
  add(spec.snapshot_every > 0, "snapshots");
  return text.empty() ? "summary only" : text;
}

// The box of the calibration at the scene's ν: see measure_rate.
double calibration_box(const engine::Scene& scene, double max_box) {
  if (scene.nu > kSmallBoxDensity) return scene.box;
  const double enough =
      std::sqrt(kMinParticles * M_PI * engine::kRadius * engine::kRadius / scene.nu);
  return std::min(scene.box, std::max(max_box, enough));
}
}  // namespace

RateMeasurement measure_rate(engine::Scene scene, double seconds, bool track_collisions,
                             double max_box) {
  // A smaller box at the same ν, so that setting up a large box does not dominate the
  // calibration. Above ν = 0.8 placement depends on how a lattice fits the box (a box that fits
  // badly can take many seconds to fail), so dense scenes keep the run's own box: the one that
  // must work anyway. Should a small box fail, fall back to the run's own.
  const double own_box = scene.box;
  scene.box = calibration_box(scene, max_box);
  std::unique_ptr<engine::Simulation> sim;
  try {
    sim = std::make_unique<engine::Simulation>(scene);
  } catch (const engine::SceneError&) {
    if (scene.box == own_box) throw;
    scene.box = own_box;
    sim = std::make_unique<engine::Simulation>(scene);
  }
  DiscardingSink sink;
  if (track_collisions) sim->start_tracking(&sink);
  sim->advance(100);  // the first neighbour builds and contacts of the fresh packing, untimed

  const auto start = Clock::now();
  const auto budget = std::chrono::duration<double>(seconds);
  std::uint64_t steps = 0;
  std::uint64_t chunk = 10;
  double elapsed = 0.0;
  do {
    sim->advance(chunk);
    steps += chunk;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    // Grow the chunk so the clock is read a few hundred times at most.
    if (elapsed < budget.count() / 100.0) chunk *= 2;
  } while (elapsed < budget.count());
  if (track_collisions) sim->stop_tracking();

  RateMeasurement m;
  m.nu = scene.nu;
  m.box = scene.box;
  m.particles = sim->size();
  m.steps = steps;
  m.seconds = elapsed;
  m.particle_steps_per_second =
      static_cast<double>(steps) * static_cast<double>(m.particles) / std::max(elapsed, 1e-9);
  m.tracked_collisions = track_collisions;
  return m;
}

RateMeasurement measure_run(const schema::RunSpec& spec, double seconds, double max_box) {
  schema::RunSpec calibration = spec;
  const double own_box = spec.scene.box;
  if (!spec.initial) calibration.scene.box = calibration_box(spec.scene, max_box);
  // A placement that fails in the small box falls back to the run's own (see measure_rate).
  std::optional<engine::Simulation> sim;
  try {
    sim.emplace(start_simulation(calibration));
  } catch (const engine::SceneError&) {
    if (calibration.scene.box == own_box) throw;
    calibration.scene.box = own_box;
    sim.emplace(start_simulation(calibration));
  }

  // The warm-up: plain steps, after a short untimed start.
  RateMeasurement m;
  m.nu = calibration.scene.nu;
  m.box = calibration.scene.box;
  m.particles = sim->size();
  sim->advance(100);
  const double half = 0.5 * seconds;
  const auto start = Clock::now();
  std::uint64_t chunk = 10;
  do {
    sim->advance(chunk);
    m.steps += chunk;
    m.seconds = seconds_since(start);
    if (m.seconds < half / 100.0) chunk *= 2;
  } while (m.seconds < half);
  sim.reset();
  const double n = static_cast<double>(m.particles);
  m.particle_steps_per_second = static_cast<double>(m.steps) * n / std::max(m.seconds, 1e-9);

  // The window, through execute_run into a throw-away store: the same sampling, g(r), tracking,
  // rows and snapshots as the run, committed as a run commits them. It stops at a sample
  // boundary once its half of the budget is spent (a checkpoint commit, as a run's last one).
  calibration.protocol.warmup_steps = 0;
  const ScratchFolder scratch;
  ExecuteOptions options;
  options.checkpoint_seconds = 0;  // no commits by the clock: the one at the stop writes the rows
  // The poll comes at every sample; with g(r) the window covers one g(r) evaluation at least
  // (it is the most expensive part of a sample and would otherwise be hit or missed by chance).
  const std::uint64_t least_samples =
      spec.record.pair_distribution ? std::max<std::uint64_t>(spec.protocol.gr_interval, 1) : 1;
  std::optional<Clock::time_point> first_poll;
  std::uint64_t polls = 0;
  options.stop_requested = [&first_poll, &polls, half, least_samples] {
    if (!first_poll) first_poll = Clock::now();
    return ++polls > least_samples && seconds_since(*first_poll) >= half;
  };
  const RunResult window = execute_run(calibration, scratch.path() / "calibration.sqlite", options);
  m.window_steps = window.session_steps;
  m.window_seconds = window.session_seconds - window.setup_seconds;
  m.window_particle_steps_per_second =
      static_cast<double>(m.window_steps) * n / std::max(m.window_seconds, 1e-9);
  m.window_collisions = window.collisions;
  m.window_sample_rows = window.samples;
  m.window_recording = recording_text(spec);
  m.tracked_collisions = false;
  // What execute_run does before its first step: the store, and placing the disks.
  m.setup_seconds_per_particle = window.setup_seconds / n;
  return m;
}

CostModel::CostModel(std::vector<RateMeasurement> measurements)
    : measurements_(std::move(measurements)) {
  if (measurements_.empty()) throw std::invalid_argument("a cost model needs a measurement");
  for (const auto& m : measurements_)
    if (!(m.particle_steps_per_second > 0.0))
      throw std::invalid_argument("a measured speed must be > 0 particle-steps/s");
  std::sort(measurements_.begin(), measurements_.end(),
            [](const RateMeasurement& a, const RateMeasurement& b) { return a.nu < b.nu; });
}

CostModel CostModel::fixed(double particle_steps_per_second) {
  RateMeasurement m;
  m.particle_steps_per_second = particle_steps_per_second;
  CostModel model({m});
  model.fixed_ = true;
  return model;
}

double CostModel::interpolate(double nu, double (*value)(const RateMeasurement&)) const {
  const auto& m = measurements_;
  if (fixed_ || nu <= m.front().nu) return value(m.front());
  if (nu >= m.back().nu) return value(m.back());
  const auto upper = std::upper_bound(m.begin(), m.end(), nu,
                                      [](double x, const RateMeasurement& r) { return x < r.nu; });
  const auto lower = upper - 1;
  const double f = (nu - lower->nu) / (upper->nu - lower->nu);
  return value(*lower) + f * (value(*upper) - value(*lower));
}

double CostModel::rate_at(double nu) const {
  return interpolate(nu, [](const RateMeasurement& m) { return m.particle_steps_per_second; });
}

double CostModel::window_rate_at(double nu) const {
  return interpolate(nu, [](const RateMeasurement& m) {
    return m.window_particle_steps_per_second > 0 ? m.window_particle_steps_per_second
                                                  : m.particle_steps_per_second;
  });
}

double CostModel::setup_seconds_per_particle_at(double nu) const {
  return interpolate(nu, [](const RateMeasurement& m) { return m.setup_seconds_per_particle; });
}

double CostModel::seconds(const PlannedRun& run) const {
  const double nu = run.spec.scene.nu;
  const double n = static_cast<double>(run.particle_count());
  const auto& protocol = run.spec.protocol;
  return n * setup_seconds_per_particle_at(nu) +
         n * static_cast<double>(protocol.warmup_steps) / rate_at(nu) +
         n * static_cast<double>(protocol.measure_steps) / window_rate_at(nu);
}

double CostModel::seconds(const Campaign& campaign) const {
  double total = 0.0;
  for (const auto& run : campaign.runs) total += seconds(run);
  return total;
}

CostModel calibrate(const Campaign& campaign, const CalibrationOptions& options) {
  if (campaign.runs.empty()) throw std::invalid_argument("calibrate: the campaign has no runs");
  // The most expensive run at each density stands for that density.
  std::map<double, const PlannedRun*> representative;
  for (const auto& run : campaign.runs) {
    auto& slot = representative[run.spec.scene.nu];
    if (slot == nullptr || run.particle_steps() > slot->particle_steps()) slot = &run;
  }
  std::vector<const PlannedRun*> chosen;
  for (const auto& [nu, run] : representative) chosen.push_back(run);
  const std::size_t k = std::max<std::size_t>(1, options.max_densities);
  if (chosen.size() > k) {
    std::vector<const PlannedRun*> spread;
    for (std::size_t i = 0; i < k; ++i)
      spread.push_back(chosen[k == 1 ? 0 : i * (chosen.size() - 1) / (k - 1)]);
    chosen = spread;
  }
  const double each = std::max(0.05, options.seconds / static_cast<double>(chosen.size()));
  std::vector<RateMeasurement> measurements;
  std::string failures;
  for (const PlannedRun* run : chosen) {
    try {
      measurements.push_back(measure_run(run->spec, each, options.max_box));
    } catch (const engine::SceneError& e) {
      failures += std::string(failures.empty() ? "" : "; ") + e.what();
    } catch (const std::exception& e) {
      // A run that fails (unstable, out of memory) is the campaign's problem as much as the
      // calibration's: say which grid point, and that this was plan's throw-away run.
      throw std::runtime_error("the speed calibration's throw-away run of the grid point (" +
                               runner::describe(*run, runner::varying_parameters(campaign)) +
                               ") failed: " + e.what() +
                               "; the campaign's own run of that point will likely fail alike");
    }
  }
  if (measurements.empty())
    throw std::runtime_error("the speed calibration could not set up any scene: " + failures);
  CostModel model(std::move(measurements));
  if (!failures.empty())
    model.warnings_.push_back("the speed calibration could not set up every scene (" + failures +
                              "); those densities use the nearest measured speed");
  return model;
}

std::map<std::string, GridTotals> totals_by_grid(const Campaign& campaign, const CostModel& cost) {
  std::map<std::string, GridTotals> totals;
  for (const auto& run : campaign.runs) {
    auto& t = totals[run.grid];
    ++t.runs;
    t.particle_steps += run.particle_steps();
    t.seconds += cost.seconds(run);
  }
  return totals;
}

AutoWarmupBound auto_warmup_bound(const Campaign& campaign, const CostModel& cost) {
  AutoWarmupBound b;
  for (const auto& run : campaign.runs) {
    const auto& spec = run.spec;
    if (!spec.auto_warmup.active) continue;
    ++b.runs;
    const std::uint64_t window = spec.protocol.measure_steps;
    const std::uint64_t room = spec.auto_warmup.max_warmup_steps - spec.protocol.warmup_steps;
    const double extra = static_cast<double>(room / window * window);
    b.extra_particle_steps += extra * static_cast<double>(run.particle_count());
    b.extra_seconds += cost.seconds(run) * extra / static_cast<double>(run.steps());
  }
  return b;
}

}  // namespace spinshear::planning
