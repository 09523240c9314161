// The read side of a run's rows in a store: the runs, a run's window and its summaries.
#include <sqlite3.h>

#include <map>
#include <string>

#include "spinshear/schema/run_store.hpp"

namespace spinshear::schema {

using engine::Observable;

namespace {}  // namespace

std::vector<StoredRun> stored_runs(Store& store) {
  // A store opened read-only is not migrated: one older than version 6 has no cpu_seconds.
  const std::string cpu_seconds =
      store.has_column("runs", "cpu_seconds") ? "coalesce(cpu_seconds, 0)" : "0";
  Statement s = store.prepare(
      "SELECT run, run_id, canonical, status, coalesce(error, ''), code_version, host, "
      "started_at, coalesce(finished_at, ''), N, steps, sessions, wall_seconds, "
      "coalesce(particle_steps_per_second, 0), coalesce(neighbour_builds, 0), " +
      cpu_seconds + ", warmup_steps FROM runs ORDER BY run");
  std::vector<StoredRun> runs;
  while (s.step()) {
    StoredRun r;
    r.run = s.column_int(0);
    r.run_id = s.column_text(1);
    r.canonical = s.column_text(2);
    r.status = parse_run_status(s.column_text(3), store.path(), r.run_id);
    r.error = s.column_text(4);
    r.code_version = s.column_text(5);
    r.host = s.column_text(6);
    r.started_at = s.column_text(7);
    r.finished_at = s.column_text(8);
    r.particles = static_cast<std::uint64_t>(s.column_int(9));
    r.steps = static_cast<std::uint64_t>(s.column_int(10));
    r.sessions = static_cast<std::uint64_t>(s.column_int(11));
    r.wall_seconds = s.column_double(12);
    r.particle_steps_per_second = s.column_double(13);
    r.neighbour_builds = static_cast<std::uint64_t>(s.column_int(14));
    r.cpu_seconds = s.column_double(15);
    r.warmup_steps = static_cast<std::uint64_t>(s.column_int(16));
    runs.push_back(std::move(r));
  }
  return runs;
}

StoredWindow stored_window(Store& store, std::int64_t run) {
  const bool grown_schema = store.has_column("runs", "target_error");
  Statement s = store.prepare(std::string("SELECT measure_steps, ") +
                              (grown_schema ? "(SELECT count(*) FROM checkpoints AS c WHERE "
                                              "c.run = r.run AND c.final = 1)"
                                            : "0") +
                              " FROM runs AS r WHERE r.run = ?");
  s.bind(1, run);
  if (!s.step()) throw StoreError(store.path(), "has no run " + std::to_string(run));
  StoredWindow w;
  w.measured_steps = static_cast<std::uint64_t>(s.column_int(0));
  w.can_grow = s.column_int(1) > 0;
  return w;
}

engine::Summary load_summary(Store& store, std::int64_t run) {
  engine::Summary summary;
  std::map<std::string, engine::BlockEstimate> estimates;
  Statement s = store.prepare(
      "SELECT observable, mean, stderr, samples, blocks, block_length, correlation_time, "
      "converged, drift, drift_stderr, drift_z, stationary FROM summaries WHERE run = ?");
  s.bind(1, run);
  while (s.step()) {
    engine::BlockEstimate e;
    e.mean = s.column_double(1);
    e.standard_error = s.column_double(2);
    e.samples = static_cast<std::uint64_t>(s.column_int(3));
    e.blocks = static_cast<std::uint64_t>(s.column_int(4));
    e.block_length = static_cast<std::uint64_t>(s.column_int(5));
    e.correlation_time = s.column_double(6);
    e.converged = s.column_int(7) != 0;
    e.drift.difference = s.column_double(8);
    e.drift.error = s.column_double(9);
    e.drift.z = s.column_double(10);
    if (!s.is_null(11)) e.drift.stationary = s.column_int(11) != 0;
    estimates[s.column_text(0)] = e;
  }
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const std::string name(engine::name(static_cast<Observable>(k)));
    auto it = estimates.find(name);
    if (it == estimates.end())
      throw StoreError(store.path(), "run " + std::to_string(run) + " has no stored summary of " +
                                         name + ": is the run complete?");
    summary.observables[k] = it->second;
  }
  if (auto it = estimates.find("g0"); it != estimates.end()) summary.g0 = it->second;
  if (auto it = estimates.find("g0_fit"); it != estimates.end()) summary.g0_fit = it->second;

  Statement results = store.prepare(
      "SELECT x.samples, x.gr_samples, x.max_overlap, x.profile_deviation, r.g0_fit_width, "
      "r.gamma_dot, x.g0_window, x.g0_peak_width FROM run_results AS x JOIN runs AS r "
      "ON r.run = x.run WHERE x.run = ?");
  results.bind(1, run);
  if (!results.step())
    throw StoreError(store.path(), "run " + std::to_string(run) + " has no stored results");
  summary.samples = static_cast<std::uint64_t>(results.column_int(0));
  summary.gr_samples = static_cast<std::uint64_t>(results.column_int(1));
  summary.max_overlap = results.column_double(2);
  summary.profile_deviation = results.column_double(5) > 0
                                  ? results.column_double(3)
                                  : std::numeric_limits<double>::quiet_NaN();  // see the writer
  summary.g0_fit_width = results.column_double(4);
  summary.g0_window.window = results.column_double(6);
  summary.g0_window.peak_width =
      results.is_null(7) ? std::numeric_limits<double>::infinity() : results.column_double(7);

  Statement profile = store.prepare(
      "SELECT y, velocity_x, affine_velocity_x, omega, nu FROM profiles WHERE run = ? ORDER BY "
      "bin");
  profile.bind(1, run);
  while (profile.step())
    summary.profile.push_back({profile.column_double(0), profile.column_double(1),
                               profile.column_double(3), profile.column_double(4),
                               profile.column_double(2)});
  Statement gr = store.prepare("SELECT r, g FROM pair_distribution WHERE run = ? ORDER BY bin");
  gr.bind(1, run);
  while (gr.step()) {
    summary.gr_r.push_back(gr.column_double(0));
    summary.gr_g.push_back(gr.column_double(1));
  }
  return summary;
}

}  // namespace spinshear::schema
