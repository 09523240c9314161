#include "spinshear/runner/cost.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include "spinshear/engine/simulation.hpp"

namespace spinshear::runner {

namespace {
constexpr double kSmallBoxDensity = 0.8;
constexpr double kMinParticles = 500.0;

class DiscardingSink : public engine::CollisionSink {
 public:
  void on_collision(const engine::CollisionRecord&) override { ++count_; }

 private:
  std::uint64_t count_ = 0;
};
}  // namespace

RateMeasurement measure_rate(engine::Scene scene, double seconds, bool track_collisions,
                             double max_box) {
  // A smaller box at the same ν, so that setting up a large box does not dominate the
  // calibration. Above ν = 0.8 placement depends on how a lattice fits the box (a box that fits
  // badly can take many seconds to fail), so dense scenes keep the run's own box: the one that
  // must work anyway. Should a small box fail, fall back to the run's own.
  const double own_box = scene.box;
  if (scene.nu <= kSmallBoxDensity) {
    // ... but with enough disks that the per-step overheads weigh as little as in a real run.
    const double enough =
        std::sqrt(kMinParticles * M_PI * engine::kRadius * engine::kRadius / scene.nu);
    scene.box = std::min(own_box, std::max(max_box, enough));
  }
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

  using Clock = std::chrono::steady_clock;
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

double CostModel::rate_at(double nu) const {
  const auto& m = measurements_;
  if (fixed_ || nu <= m.front().nu) return m.front().particle_steps_per_second;
  if (nu >= m.back().nu) return m.back().particle_steps_per_second;
  const auto upper = std::upper_bound(m.begin(), m.end(), nu,
                                      [](double x, const RateMeasurement& r) { return x < r.nu; });
  const auto lower = upper - 1;
  const double f = (nu - lower->nu) / (upper->nu - lower->nu);
  return lower->particle_steps_per_second +
         f * (upper->particle_steps_per_second - lower->particle_steps_per_second);
}

double CostModel::seconds(const PlannedRun& run) const {
  return run.particle_steps() / rate_at(run.spec.scene.nu);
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
      measurements.push_back(
          measure_rate(run->spec.scene, each, run->spec.record.collisions, options.max_box));
    } catch (const engine::SceneError& e) {
      failures += std::string(failures.empty() ? "" : "; ") + e.what();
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

}  // namespace spinshear::runner
