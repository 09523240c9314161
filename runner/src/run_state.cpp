// The state of a run in its campaign folder (campaign_dir.hpp): what `status` shows and why a
// run is pending, from its store, its lock and its files; and the adoption of stores made
// before the window left the run's identity.
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/run_row.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

const char* to_string(RunState state) {
  switch (state) {
    case RunState::never_started:
      return "pending";
    case RunState::interrupted:
      return "pending";
    case RunState::running:
      return "running";
    case RunState::failed:
      return "failed";
    case RunState::grows:
      return "pending";
    case RunState::complete:
      return "done";
  }
  return "?";
}

std::string RunStatus::reason() const {
  switch (state) {
    case RunState::never_started:
      return window.empty() ? "never started" : window;
    case RunState::interrupted:
      if (checkpoint)
        return "interrupted at step " + std::to_string(steps) + " of " +
               std::to_string(total_steps) + "; resumes from its checkpoint";
      return "interrupted before its first checkpoint; starts over";
    case RunState::running:
      return "running: " + holder + (target.empty() ? "" : "; target " + target);
    case RunState::grows:
      return "complete but " + window + "; grows from its final state";
    case RunState::failed:
      return "failed: " + error;
    case RunState::complete:
      return "complete" + (finished_at.empty() ? "" : " " + finished_at) +
             (drift.empty() ? "" : "; window not stationary: " + drift);
  }
  return "";
}

namespace {

// The drift tests σ_+, p and T_t fail in a complete run's window (schema version 7 on).
std::string drift_of(schema::Store& store) {
  if (!store.has_column("summaries", "stationary")) return "";
  schema::Statement s = store.prepare(
      "SELECT observable, drift_z FROM summaries WHERE stationary = 0 AND observable IN "
      "('sigma_plus', 'pressure', 'T_t') ORDER BY observable");
  std::string drift;
  while (s.step())
    drift += fmt::format("{}{} (z = {:.2g})", drift.empty() ? "" : ", ", s.column_text(0),
                         s.column_double(1));
  return drift;
}

RunStatus inspect(const CampaignDir& dir, const std::string& id, std::uint64_t total_steps,
                  const schema::RunSpec* spec) {
  RunStatus status;
  status.id = id;
  status.total_steps = total_steps;
  const fs::path store_path = dir.store(id);
  const std::optional<LockHolder> holder = lock_holder_info(dir.lock_file(id));
  std::string store_error;
  bool have_store = false;
  std::optional<schema::RunStatus> stored_status;
  if (fs::exists(store_path)) {
    try {
      schema::Store store(store_path, {.read_only = true, .create = false});
      schema::Statement s = store.prepare(
          "SELECT status, coalesce(error, ''), steps, sessions, wall_seconds, N, "
          "warmup_steps + measure_steps, coalesce(finished_at, ''), "
          "(SELECT count(*) FROM checkpoints) FROM runs");
      if (s.step()) {
        have_store = true;
        stored_status = schema::parse_run_status(s.column_text(0), store_path, id);
        status.error = s.column_text(1);
        status.steps = static_cast<std::uint64_t>(s.column_int(2));
        status.sessions = static_cast<std::uint64_t>(s.column_int(3));
        status.wall_seconds = s.column_double(4);
        status.particles = static_cast<std::uint64_t>(s.column_int(5));
        if (status.total_steps == 0)
          status.total_steps = static_cast<std::uint64_t>(s.column_int(6));
        status.finished_at = s.column_text(7);
        status.checkpoint = s.column_int(8) > 0;
        // An auto warm-up's window starts where the store says (it moves on as windows drift).
        if (spec != nullptr && spec->auto_warmup.active)
          status.total_steps = static_cast<std::uint64_t>(s.column_int(6));
        if (spec != nullptr && stored_status == schema::RunStatus::complete) {
          s = schema::Statement();
          const WindowVerdict verdict = window_verdict(store, 1, *spec);
          if (!verdict.satisfied) status.window = verdict.reason;
        }
        if (stored_status == schema::RunStatus::complete) status.drift = drift_of(store);
      }
    } catch (const std::exception& e) {
      store_error = e.what();
    }
  }
  // A store removed by `merge --prune`: the run is in the database pruned.txt names.
  if (!fs::exists(store_path) && !holder && fs::exists(dir.pruned_file(id))) {
    const std::string database = dir.pruned_database(id).value_or(fs::path()).string();
    try {
      schema::Store store(database, {.read_only = true, .create = false});
      schema::Statement s = store.prepare(
          "SELECT run, steps, sessions, wall_seconds, N, warmup_steps + measure_steps, "
          "coalesce(finished_at, '') FROM runs WHERE run_id = ? AND status = ?");
      s.bind(1, std::string_view(id)).bind(2, to_string(schema::RunStatus::complete));
      if (s.step()) {
        const std::int64_t run = s.column_int(0);
        const RunStatus empty = status;  // what a run redone from the start shows
        status.steps = static_cast<std::uint64_t>(s.column_int(1));
        status.sessions = static_cast<std::uint64_t>(s.column_int(2));
        status.wall_seconds = s.column_double(3);
        status.particles = static_cast<std::uint64_t>(s.column_int(4));
        if (status.total_steps == 0)
          status.total_steps = static_cast<std::uint64_t>(s.column_int(5));
        status.finished_at = s.column_text(6) + " (store pruned; in " + database + ")";
        s = schema::Statement();
        const WindowVerdict verdict =
            spec ? window_verdict(store, run, *spec) : WindowVerdict{true, false, 0, ""};
        if (verdict.satisfied) {
          status.state = RunState::complete;
          return status;
        }
        status = empty;
        status.window = "its store was pruned after it was merged into " + database + " (" +
                        verdict.reason +
                        "): a pruned run cannot grow, so it is redone from the start";
        return status;
      }
      status.window = database + " no longer holds the pruned run: it is redone from the start";
    } catch (const std::exception& e) {
      status.window = "its store was pruned and its database cannot be read (" +
                      std::string(e.what()) + "): it is redone from the start";
    }
    return status;  // never started: nothing of it is left here
  }
  if (holder) {
    status.state = RunState::running;
    status.holder = holder->description;
    status.target = holder->target;
    if (holder->step && *holder->step > status.steps) {
      status.steps = *holder->step;
      status.live = true;
    }
    return status;
  }
  if (have_store && stored_status == schema::RunStatus::complete) {
    status.state = status.window.empty() ? RunState::complete : RunState::grows;
    status.error.clear();
    return status;
  }
  if (have_store && stored_status == schema::RunStatus::failed) {
    status.state = RunState::failed;
    if (status.error.empty()) status.error = "(no message stored)";
    return status;
  }
  if (fs::exists(dir.failure_file(id))) {
    status.state = RunState::failed;
    status.error = read_file(dir.failure_file(id));
    while (!status.error.empty() && status.error.back() == '\n') status.error.pop_back();
    return status;
  }
  if (!store_error.empty()) {
    status.state = RunState::failed;
    status.error = "its store cannot be read: " + store_error;
    return status;
  }
  status.error.clear();
  status.state = fs::exists(store_path) ? RunState::interrupted : RunState::never_started;
  return status;
}

}  // namespace

RunStatus inspect_run(const CampaignDir& dir, const PlannedRun& run) {
  const std::uint64_t total =
      run.spec.protocol.warmup_steps + (run.spec.target.active() ? run.spec.target.max_measure_steps
                                                                 : run.spec.protocol.measure_steps);
  RunStatus status = inspect(dir, run.id(), total, &run.spec);
  if (status.particles == 0) status.particles = run.particle_count();
  return status;
}

RunStatus inspect_run(const CampaignDir& dir, const std::string& id) {
  return inspect(dir, id, 0, nullptr);
}

std::vector<std::string> adopt_stored_runs(const CampaignDir& dir, Campaign& campaign,
                                           bool retire) {
  std::vector<std::string> notices;
  std::set<std::string> planned;
  for (const PlannedRun& run : campaign.runs) planned.insert(run.spec.id());
  // A run without the collisions' books whose folder is missing is served by the store of the
  // same run with them (made while they were on by default), unless the campaign plans that
  // run as well.
  std::size_t booked = 0;
  for (PlannedRun& run : campaign.runs) {
    const std::optional<schema::RunSpec> twin = run.spec.booked();
    if (!twin || fs::exists(dir.run_dir(run.spec.id())) || planned.contains(twin->id())) continue;
    if (fs::exists(dir.run_dir(twin->id())) || fs::exists(dir.run_dir(twin->legacy_id()))) {
      run.spec = *twin;
      ++booked;
    }
  }
  if (booked > 0)
    notices.push_back(std::to_string(booked) + (booked == 1 ? " run is" : " runs are") +
                      " stored with the collisions' energy books (record.collision_books, on by "
                      "default before): they go on with them");
  planned.clear();
  for (PlannedRun& run : campaign.runs) {
    const std::string id = run.spec.id(), legacy = run.spec.legacy_id();
    if (!fs::exists(dir.run_dir(id)) && fs::exists(dir.run_dir(legacy))) run.stored_id = legacy;
    planned.insert(run.id());
  }
  // Folders of version 1 that no planned run takes but whose physics one of them has (with the
  // books: those stores predate the choice).
  std::map<std::string, const PlannedRun*> by_physics;
  // (An adopted run is served by its folder: another older folder of it is no concern here.)
  for (const PlannedRun& run : campaign.runs)
    if (run.stored_id.empty())
      by_physics.emplace(run.spec.booked().value_or(run.spec).canonical(), &run);
  for (const std::string& id : dir.run_ids()) {
    if (planned.contains(id) || !fs::exists(dir.spec_file(id))) continue;
    std::string physics, window;
    std::istringstream lines(read_file(dir.spec_file(id)));
    for (std::string line; std::getline(lines, line);) {
      if (line.starts_with("measure_steps="))
        window = line.substr(14);
      else
        physics += line + "\n";
    }
    if (window.empty()) continue;
    const auto it = by_physics.find(physics);
    if (it == by_physics.end()) continue;
    std::string where = "the old folder is left as it is";
    if (retire && !lock_holder(dir.lock_file(id))) {
      const fs::path moved = dir.root() / "superseded" / id;
      std::error_code ec;
      fs::create_directories(moved.parent_path(), ec);
      fs::rename(dir.run_dir(id), moved, ec);
      where = ec ? "the old folder could not be moved: " + ec.message()
                 : "the old folder is moved to " + moved.string();
    }
    notices.push_back("run folder " + dir.run_dir(id).string() + " holds run " + it->second->id() +
                      " over " + window +
                      " steps, made by an older spinshear without the final state a run "
                      "grows from: the run is redone from the start over " +
                      std::to_string(it->second->spec.protocol.measure_steps) + " steps (" + where +
                      ")");
  }
  return notices;
}

}  // namespace spinshear::runner
