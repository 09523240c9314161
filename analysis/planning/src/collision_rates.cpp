#include "spinshear/planning/collision_rates.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <iterator>
#include <mutex>
#include <thread>

#include "spinshear/engine/simulation.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/run_one.hpp"
#include "spinshear/runner/start_simulation.hpp"

namespace spinshear::planning {

using runner::PlannedRun;

namespace {

constexpr double kOwnBoxDensity = 0.8;  // denser: the run's own box (its placement needs it)

class CountingSink : public engine::CollisionSink {
 public:
  // Every record, as a run's store keeps every one (those still going at the end too).
  void on_collision(const engine::CollisionRecord&) override { ++count_; }
  std::uint64_t count() const { return count_; }

 private:
  std::uint64_t count_ = 0;
};

bool measurable(const PlannedRun& run) {
  const schema::RunSpec& spec = run.spec;
  return spec.record.collisions && spec.scene.gamma_dot > 0.0 && !spec.initial;
}

std::uint64_t steps_of(double strain, const engine::Scene& scene) {
  return static_cast<std::uint64_t>(std::llround(strain / (scene.dt * scene.gamma_dot)));
}

}  // namespace

std::string collision_state_key(const PlannedRun& run) {
  schema::RunSpec k = run.spec;
  k.scene.tau = 0.0;
  k.scene.box = 0.0;
  k.scene.seed = 0;
  k.torque_form = schema::TorqueForm::tau;
  k.replica = 0;
  k.protocol = {};
  k.record = {};
  k.measurement = {};
  k.numerical = {};
  k.snapshot_every = 0;
  k.target = {};
  k.auto_warmup = {};
  return k.canonical();
}

double collision_calibration_box(const PlannedRun& run, const CollisionCalibration& c) {
  const engine::Scene& scene = run.spec.scene;
  if (scene.nu > kOwnBoxDensity) return scene.box;
  const double holds = std::sqrt(c.min_particles * M_PI * engine::kRadius * engine::kRadius /
                                 std::max(scene.nu, 1e-6));
  return std::min(scene.box, std::max(c.min_box, holds));
}

CollisionRateMeasurement measure_collision_rate(const PlannedRun& run,
                                                const CollisionCalibration& c) {
  const auto start = std::chrono::steady_clock::now();
  schema::RunSpec spec = run.spec;
  spec.scene.box = collision_calibration_box(run, c);
  spec.numerical.threads = 1;
  engine::Simulation sim = runner::start_simulation(spec);
  const double warmup = std::max(c.warmup_strain, c.dilute_warmup / std::max(spec.scene.nu, 1e-6));
  sim.advance(steps_of(warmup, spec.scene));
  CountingSink sink;
  sim.start_tracking(&sink);
  const std::uint64_t window = std::max<std::uint64_t>(1, steps_of(c.window_strain, spec.scene));
  sim.advance(window);
  sim.stop_tracking();

  CollisionRateMeasurement m;
  m.nu = spec.scene.nu;
  m.mu = spec.scene.mu;
  m.restitution = spec.scene.restitution;
  m.gamma_dot = spec.scene.gamma_dot;
  m.tau = spec.scene.tau;
  m.tau_scaled = spec.tau_scaled();
  m.box = spec.scene.box;
  m.particles = sim.size();
  m.warmup_strain = warmup;
  m.window_strain = static_cast<double>(window) * spec.scene.dt * spec.scene.gamma_dot;
  m.collisions = sink.count();
  m.per_disk_per_strain =
      static_cast<double>(m.collisions) / (static_cast<double>(m.particles) * m.window_strain);
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

void CollisionRates::add(const std::string& key, const CollisionRateMeasurement& m) {
  by_state_[key][m.tau] = measurements_.size();
  measurements_.push_back(m);
}

bool CollisionRates::covers(const PlannedRun& run) const {
  return measurable(run) && by_state_.count(collision_state_key(run)) > 0;
}

double CollisionRates::per_disk_per_strain(const PlannedRun& run) const {
  const auto& at = by_state_.at(collision_state_key(run));
  const double tau = run.spec.scene.tau;
  const auto first = at.begin(), last = std::prev(at.end());
  const CollisionRateMeasurement& lo = measurements_[first->second];
  const CollisionRateMeasurement& hi = measurements_[last->second];
  if (first == last || !(tau > lo.tau)) return lo.per_disk_per_strain;
  if (!(tau < hi.tau)) return hi.per_disk_per_strain;
  const double f = (tau - lo.tau) / (hi.tau - lo.tau);
  return lo.per_disk_per_strain + f * (hi.per_disk_per_strain - lo.per_disk_per_strain);
}

CollisionRates measure_collision_rates(
    const runner::Campaign& campaign, const CollisionCalibration& c,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  // Per state, the runs at its smallest and its largest torque.
  std::map<std::string, std::pair<const PlannedRun*, const PlannedRun*>> ends;
  for (const PlannedRun& run : campaign.runs) {
    if (!measurable(run)) continue;
    auto [it, fresh] = ends.try_emplace(collision_state_key(run), &run, &run);
    if (fresh) continue;
    if (run.spec.scene.tau < it->second.first->spec.scene.tau) it->second.first = &run;
    if (run.spec.scene.tau > it->second.second->spec.scene.tau) it->second.second = &run;
  }
  std::vector<std::pair<std::string, const PlannedRun*>> jobs;
  for (const auto& [key, pair] : ends) {
    jobs.emplace_back(key, pair.first);
    if (pair.second->spec.scene.tau != pair.first->spec.scene.tau)
      jobs.emplace_back(key, pair.second);
  }
  CollisionRates rates;
  if (jobs.empty()) return rates;
  const auto start = std::chrono::steady_clock::now();
  std::vector<CollisionRateMeasurement> results(jobs.size());
  std::vector<std::string> failures(jobs.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex report;
  auto work = [&] {
    for (std::size_t k = next++; k < jobs.size(); k = next++) {
      try {
        results[k] = measure_collision_rate(*jobs[k].second, c);
      } catch (const std::exception& e) {
        // A state that cannot be set up in the small box keeps the table's rate; its run will
        // say what is wrong with it.
        failures[k] = e.what();
      }
      const std::lock_guard lock(report);
      ++done;
      if (progress) progress(done, jobs.size());
    }
  };
  const std::size_t threads =
      std::clamp<std::size_t>(c.threads > 0 ? c.threads : runner::available_cpus(), 1, jobs.size());
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    if (failures[k].empty())
      rates.add(jobs[k].first, results[k]);
    else
      rates.warnings.push_back(
          "the collision rate of the grid point (" +
          runner::describe(*jobs[k].second, runner::varying_parameters(campaign)) +
          ") could not be measured (" + failures[k] + "): its runs use the table c(nu)");
  }
  rates.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rates;
}

}  // namespace spinshear::planning
