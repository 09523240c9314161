// spinshear._core's campaign functions, for spinshear.Campaign (docs/python.md): each calls the
// libraries the subcommand of the same name calls (plan, run, status, merge, tables), and hands
// back what the command prints as Python values; the package makes the DataFrames.
#include "spinshear/analysis/campaign.hpp"

#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/plots.hpp"
#include "spinshear/analysis/tables_output.hpp"
#include "spinshear/planning/cost.hpp"
#include "spinshear/planning/disk_estimate.hpp"
#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/campaign_status.hpp"
#include "spinshear/runner/diagnostics.hpp"
#include "spinshear/runner/local_backend.hpp"
#include "spinshear/runner/merge_runs.hpp"
#include "spinshear/runner/slurm_backend.hpp"
#include "spinshear/schema/parameters.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
namespace runner = spinshear::runner;
namespace planning = spinshear::planning;
namespace sc = spinshear::schema;
namespace sa = spinshear::analysis;

namespace spinshear::python {

namespace {

PyObject* campaign_error = nullptr;

// The campaign file, read and expanded as `spinshear plan` and `run` read it; a file with
// problems raises spinshear.CampaignError (a ValueError) with every diagnostic.
runner::Campaign load(const fs::path& file, double max_memory_bytes = 0) {
  try {
    runner::CampaignOptions options;
    options.max_memory_bytes = max_memory_bytes;
    return runner::load_campaign(file, options);
  } catch (const runner::CampaignError& e) {
    std::vector<std::string> lines;
    std::string message;
    for (const auto& d : e.diagnostics()) {
      lines.push_back(d.to_string());
      message += (message.empty() ? "" : "\n") + d.to_string();
    }
    py::object error = py::reinterpret_borrow<py::object>(campaign_error)(message);
    error.attr("diagnostics") = lines;
    PyErr_SetObject(campaign_error, error.ptr());
    throw py::error_already_set();
  }
}

// A parameter's stored value as a Python value (None for a NaN or no value).
py::object stored_value(const sc::Parameter& parameter, const sc::RunSpec& spec) {
  const sc::ParameterValue v = parameter.stored(spec);
  if (const auto* x = std::get_if<double>(&v))
    return std::isfinite(*x) ? py::object(py::float_(*x)) : py::object(py::none());
  if (const auto* n = std::get_if<std::uint64_t>(&v)) return py::int_(*n);
  if (const auto* b = std::get_if<bool>(&v)) return py::bool_(*b);
  if (const auto* t = std::get_if<std::string>(&v)) return py::str(*t);
  return py::none();
}

// `spinshear plan`: the runs with every stored parameter (by its column name) and their cost
// from the calibration on this machine (or the fixed `rate`), the totals per grid and overall.
py::dict plan(const fs::path& file, double calibration_seconds, std::optional<double> rate,
              double max_memory_bytes) {
  const runner::Campaign campaign = load(file, max_memory_bytes);
  if (rate && !(*rate > 0.0)) throw py::value_error("rate: must be > 0 particle-steps/s");
  std::optional<planning::CostModel> cost;
  {
    py::gil_scoped_release release;
    cost.emplace(
        rate ? planning::CostModel::fixed(*rate)
             : planning::calibrate(campaign, planning::CalibrationOptions{calibration_seconds}));
  }
  py::list rows;
  for (const runner::PlannedRun& run : campaign.runs) {
    py::dict row;
    row["id"] = run.id();
    row["grid"] = run.grid;
    for (const sc::Parameter& p : sc::parameters())
      if (p.stored && !p.column.empty() && !row.contains(p.column.c_str()))
        row[p.column.c_str()] = stored_value(p, run.spec);
    row["particles"] = run.particle_count();
    row["steps"] = run.steps();
    row["particle_steps"] = run.particle_steps();
    row["estimated_seconds"] = cost->seconds(run);
    rows.append(row);
  }
  py::list grids;
  const auto totals = planning::totals_by_grid(campaign, *cost);
  for (const auto& name : campaign.grids) {
    auto it = totals.find(name);
    if (it == totals.end()) continue;
    py::dict g;
    g["grid"] = name;
    g["runs"] = it->second.runs;
    g["particle_steps"] = it->second.particle_steps;
    g["estimated_seconds"] = it->second.seconds;
    grids.append(g);
  }
  std::vector<std::string> warnings = campaign.warnings;
  for (const auto& w : cost->warnings()) warnings.push_back(w);
  py::dict d;
  d["name"] = campaign.name;
  d["file"] = campaign.file;
  d["description"] = campaign.description;
  d["seed"] = campaign.seed;
  d["replicas"] = campaign.replicas;
  d["rows"] = rows;
  d["grids"] = grids;
  d["runs"] = campaign.runs.size();
  d["particle_steps"] = campaign.particle_steps();
  d["estimated_seconds"] = cost->seconds(campaign);
  d["cost_fixed"] = cost->is_fixed();
  const planning::AutoWarmupBound bound = planning::auto_warmup_bound(campaign, *cost);
  d["auto_warmup_runs"] = bound.runs;
  d["auto_warmup_max_extra_seconds"] = bound.extra_seconds;
  d["warnings"] = warnings;
  return d;
}

py::dict status_row(const runner::StatusRow& r) {
  const runner::RunStatus& s = r.status;
  py::dict row;
  row["id"] = s.id;
  row["state"] = runner::to_string(s.state);
  row["reason"] = s.reason();
  row["steps"] = s.steps;
  row["total_steps"] = s.total_steps;
  row["particles"] = s.particles;
  row["sessions"] = s.sessions;
  row["wall_seconds"] = s.wall_seconds;
  row["checkpoint"] = s.checkpoint;
  row["error"] = s.error;
  row["drift"] = s.drift;
  row["in_campaign"] = r.run != nullptr;
  if (r.run != nullptr) {
    row["strain"] = runner::strain_at(r, s.steps);
    for (const sc::Parameter& p : sc::parameters())
      if (p.stored && !p.column.empty() && !row.contains(p.column.c_str()))
        row[p.column.c_str()] = stored_value(p, r.run->spec);
  }
  if (r.task)
    row["scheduler"] = r.task->job + " " + r.task->state +
                       (r.task->reason.empty() ? "" : " (" + r.task->reason + ")");
  return row;
}

// `spinshear status`: every run of the campaign (and any other run folder) as its folder tells,
// with the scheduler's view when the campaign went to Slurm (runner::campaign_status).
py::dict status(const fs::path& file, const fs::path& dir) {
  runner::Campaign campaign = load(file);
  const runner::CampaignDir folder(dir);
  const runner::CampaignStatus status = runner::campaign_status(folder, &campaign);
  py::list rows;
  for (const auto& row : status.rows) rows.append(status_row(row));
  py::dict d;
  d["rows"] = rows;
  d["notes"] = status.notes;
  d["merged_runs"] = status.merged_runs;
  d["database"] = folder.campaign_db();
  d["scheduler_problems"] = status.scheduler.problems;
  d["done"] = status.done;
  d["running"] = status.running;
  d["failed"] = status.failed;
  d["interrupted"] = status.interrupted;
  d["never_started"] = status.never_started;
  d["not_stationary"] = status.not_stationary;
  d["percent_done"] = status.percent_done;
  d["wall_seconds"] = status.wall_seconds;
  return d;
}

py::dict merge_report(const runner::FolderMergeReport& r) {
  py::dict d;
  d["database"] = r.database;
  d["merged"] = r.merged;
  d["already_present"] = r.already_present;
  d["not_complete"] = r.not_complete;
  d["running"] = r.running;
  d["without_store"] = r.without_store;
  d["replaced"] = r.replaced;
  d["superseded"] = r.superseded;
  d["pruned"] = r.pruned;
  d["runs_in_database"] = r.runs_in_database;
  d["errors"] = r.errors;
  return d;
}

// `spinshear merge`: every complete run of the folder into its campaign.sqlite (or `out`).
py::dict merge(const fs::path& dir, const fs::path& out, bool prune) {
  const runner::CampaignDir folder(dir);
  runner::FolderMergeReport r;
  {
    py::gil_scoped_release release;
    r = runner::merge_runs(folder, out.empty() ? folder.campaign_db() : out,
                           {.prune = prune, .on_progress = nullptr});
  }
  return merge_report(r);
}

// `spinshear run` on the local backend: the same pool of `spinshear run-one` children
// (runner::run_local, with `executable`), then the merge into DIR/campaign.sqlite unless
// `merge` (the campaign's `merge` key when None) says not (the report's merge is then None).
// `progress` gets each progress report as a dict, `event` each run's event as (kind, id, message);
// SIGINT (Ctrl-C) stops the children at their next checkpoint, as `spinshear run` does on a signal,
// and the report says `stopped` (the package raises KeyboardInterrupt).
py::dict run(const fs::path& file, const fs::path& dir, std::size_t jobs, unsigned threads_per_run,
             bool skip_failed, const fs::path& executable, double progress_seconds,
             const std::optional<py::function>& progress, const std::optional<py::function>& event,
             std::optional<bool> merge) {
  runner::Campaign campaign = load(file);
  const bool merging_now = merge.value_or(campaign.merge);
  const runner::CampaignDir folder(dir);
  std::vector<std::string> notices;
  for (auto& notice : runner::adopt_stored_runs(folder, campaign, true)) notices.push_back(notice);
  folder.create();
  folder.remember_campaign(file);

  runner::LocalOptions options;
  options.jobs = jobs > 0 ? jobs : runner::available_cpus();
  options.threads_per_run = threads_per_run;
  options.retry_failed = !skip_failed;
  options.progress_seconds = progress_seconds;
  options.executable = executable;
  options.campaign_file = file;
  std::vector<const runner::PlannedRun*> merging;
  for (const runner::PlannedRun& r : campaign.runs)
    if (runner::inspect_run(folder, r).state != runner::RunState::complete) merging.push_back(&r);
  if (merging_now) options.merge_seconds = planning::estimate_merge_seconds(merging);

  std::optional<py::error_already_set> pending;  // from a callback, or KeyboardInterrupt
  bool interrupted = false;
  options.stop_requested = [&]() {
    if (pending) return true;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {  // Ctrl-C: Python's handler raised KeyboardInterrupt
      interrupted = true;
      pending.emplace();  // takes the KeyboardInterrupt, so no Python error stays set
    }
    return pending.has_value();
  };
  auto call = [&](const py::function& f, auto&&... args) {
    py::gil_scoped_acquire gil;
    if (pending) return;
    try {
      f(std::forward<decltype(args)>(args)...);
    } catch (py::error_already_set& e) {
      pending.emplace(std::move(e));
    }
  };
  if (progress)
    options.on_progress = [&](const runner::LocalProgress& p) {
      py::gil_scoped_acquire gil;
      py::list running;
      for (const auto& r : p.running)
        running.append(py::make_tuple(r.run->id(), r.step, r.total_steps, r.steps_per_second()));
      py::dict d;
      d["total"] = p.total;
      d["complete"] = p.complete;
      d["failed"] = p.failed;
      d["queued"] = p.queued;
      d["waiting"] = p.waiting;
      d["running"] = running;
      d["elapsed_seconds"] = p.elapsed_seconds;
      d["eta_seconds"] = p.eta_seconds >= 0 ? py::object(py::float_(p.eta_seconds)) : py::none();
      call(*progress, d);
    };
  if (event)
    options.on_event = [&](const runner::LocalEvent& e) {
      using Kind = runner::LocalEvent::Kind;
      const char* kind = e.kind == Kind::started          ? "started"
                         : e.kind == Kind::completed      ? "completed"
                         : e.kind == Kind::failed         ? "failed"
                         : e.kind == Kind::interrupted    ? "interrupted"
                         : e.kind == Kind::waiting        ? "waiting"
                         : e.kind == Kind::done_elsewhere ? "done_elsewhere"
                                                          : "failed_elsewhere";
      call(*event, kind, e.run->id(), e.message);
    };

  runner::LocalReport report;
  runner::FolderMergeReport merged;
  {
    py::gil_scoped_release release;
    report = runner::run_local(campaign, folder, options);
    if (merging_now) merged = runner::merge_runs(folder, folder.campaign_db());
  }
  // Ctrl-C while a callback ran raised KeyboardInterrupt in it: the same stop.
  if (pending && !interrupted && pending->matches(PyExc_KeyboardInterrupt)) interrupted = true;
  if (pending && !interrupted) {  // a callback raised: its error, after the children stopped
    pending->restore();
    throw py::error_already_set();
  }
  py::dict d;
  d["total"] = report.total;
  d["already_complete"] = report.already_complete;
  d["completed"] = report.completed;
  d["failed"] = report.failed;
  d["skipped_failed"] = report.skipped_failed;
  d["interrupted"] = report.interrupted;
  d["stopped"] = report.stopped;
  d["keyboard_interrupt"] = interrupted;
  d["failures"] = report.failures;
  d["seconds"] = report.seconds;
  d["notices"] = notices;
  d["merge"] = merging_now ? py::object(merge_report(merged)) : py::none();
  return d;
}

// What tables() reads: the folder's run stores (and the databases pruned runs name), as
// `spinshear tables DIR` reads them, so that a database merged before a run grew never stands in
// for the run's own store.
std::vector<fs::path> table_sources(const fs::path& dir) {
  return runner::CampaignDir(dir).run_stores();
}

// `spinshear tables --out OUT [--plot]`: the per-run table and every figure's tables as CSV
// files (and pictures), by the command's analysis::write_tables; returns the files written and
// the lines the command prints on stderr. `sources` names them in the CSV headers as the user
// did (a campaign folder as itself); empty: the files.
py::dict write_tables(const std::vector<fs::path>& files, const fs::path& out,
                      const std::string& where, std::size_t theta_bins, bool plot,
                      const std::vector<fs::path>& sources) {
  sa::TablesRequest request;
  request.files = files;
  request.sources = sources.empty() ? files : sources;
  request.out = out;
  request.load.runs_where = where;
  request.load.theta_bins = theta_bins;
  request.plot = plot;
  std::vector<std::string> messages;
  sa::TablesEvents events;
  events.message = [&](const std::string& line) { messages.push_back(line); };
  sa::TablesReport report;
  {
    py::gil_scoped_release release;
    report = sa::write_tables(request, events);
  }
  py::dict d;
  d["written"] = report.written;
  d["messages"] = messages;
  return d;
}

}  // namespace

void bind_campaign(py::module_& m) {
  campaign_error = PyErr_NewException("spinshear.CampaignError", PyExc_ValueError, nullptr);
  m.attr("CampaignError") = py::reinterpret_borrow<py::object>(campaign_error);
  const auto& runner_error =
      py::register_exception<runner::RunnerError>(m, "RunnerError", PyExc_RuntimeError);
  py::register_exception<runner::TargetError>(m, "TargetError", runner_error.ptr());
  m.def("default_dir", &runner::default_dir, py::arg("file"));
  m.def("campaign_plan", &plan, py::arg("file"), py::arg("calibration_seconds"), py::arg("rate"),
        py::arg("max_memory_bytes"));
  m.def("campaign_status", &status, py::arg("file"), py::arg("dir"));
  m.def("campaign_merge", &merge, py::arg("dir"), py::arg("out"), py::arg("prune"));
  m.def("campaign_run", &run, py::arg("file"), py::arg("dir"), py::arg("jobs"),
        py::arg("threads_per_run"), py::arg("skip_failed"), py::arg("executable"),
        py::arg("progress_seconds"), py::arg("progress"), py::arg("event"),
        py::arg("merge") = py::none());
  m.def("campaign_table_sources", &table_sources, py::arg("dir"));
  m.def("write_tables", &write_tables, py::arg("files"), py::arg("out"), py::arg("where"),
        py::arg("theta_bins"), py::arg("plot"), py::arg("sources") = std::vector<fs::path>{});
}

}  // namespace spinshear::python
