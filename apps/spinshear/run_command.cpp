// spinshear run: every pending run of a campaign, on this machine (a pool of run-one child
// processes) or on Slurm (a job array of run-one tasks). Finished runs are skipped, interrupted
// ones resume from their checkpoints, failed ones are reported and the others go on; the
// complete runs are merged into DIR/campaign.sqlite at the end (docs/slurm.md).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/planning/cost.hpp"
#include "spinshear/planning/disk_estimate.hpp"
#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/local_backend.hpp"
#include "spinshear/runner/merge_runs.hpp"
#include "spinshear/runner/run_one.hpp"
#include "spinshear/runner/slurm_backend.hpp"
#include "spinshear/runner/subprocess.hpp"
#include "spinshear/schema/numbers.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

struct RunOptions {
  std::string file;
  std::string dir;
  std::size_t jobs = 0;
  unsigned threads_per_run = 0;
  std::string backend = "local";
  bool dry_run = false;
  bool skip_failed = false;
  bool quiet = false;
  double progress_seconds = 5.0;
  std::size_t max_parallel = 50;
  std::vector<std::string> sbatch_args;
  bool no_merge_job = false;
  bool merge = false, no_merge = false;  // override the campaign's `merge`
  bool wait = false;
  std::string executable;
};

runner::Campaign load_or_exit(const std::string& file) {
  try {
    return runner::load_campaign(file);
  } catch (const runner::CampaignError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.to_string() << "\n";
    const std::size_t n = e.diagnostics().size();
    std::cerr << "spinshear run: " << n << (n == 1 ? " error" : " errors") << " in " << file
              << "; nothing run\n";
    throw CLI::RuntimeError(2);
  }
}

std::string strain_text(const runner::PlannedRun& run, std::uint64_t step) {
  return fmt::format("{:.3g}",
                     run.spec.scene.gamma_dot * run.spec.scene.dt * static_cast<double>(step));
}

std::string rate_text(double steps_per_second) {
  return schema::significant(steps_per_second, 2) + " steps/s";
}

// What the runs of the campaign are waiting for, in one line.
struct Census {
  std::size_t complete = 0, never_started = 0, interrupted = 0, failed = 0, running = 0;
  std::string line(std::size_t total) const {
    std::string text = std::to_string(total) + (total == 1 ? " run" : " runs") + ": " +
                       std::to_string(complete) + " complete";
    if (never_started) text += ", " + std::to_string(never_started) + " never started";
    if (interrupted) text += ", " + std::to_string(interrupted) + " interrupted (to resume)";
    if (failed) text += ", " + std::to_string(failed) + " failed before";
    if (running) text += ", " + std::to_string(running) + " being run by another process";
    return text;
  }
};

Census census(const std::vector<runner::RunStatus>& statuses) {
  Census c;
  for (const auto& s : statuses) {
    switch (s.state) {
      case runner::RunState::complete:
        ++c.complete;
        break;
      case runner::RunState::never_started:
        ++c.never_started;
        break;
      case runner::RunState::interrupted:
      case runner::RunState::grows:
        ++c.interrupted;
        break;
      case runner::RunState::failed:
        ++c.failed;
        break;
      case runner::RunState::running:
        ++c.running;
        break;
    }
  }
  return c;
}

std::string what_would_happen(const runner::RunStatus& s, bool skip_failed) {
  switch (s.state) {
    case runner::RunState::complete:
      return "skip: complete";
    case runner::RunState::never_started:
      return "run: never started";
    case runner::RunState::interrupted:
      return "resume: " + s.reason();
    case runner::RunState::grows:
      return "grow: " + s.reason();
    case runner::RunState::failed:
      return (skip_failed ? "skip (--skip-failed): " : "retry: ") + s.reason();
    case runner::RunState::running:
      return "wait for it: " + s.reason();
  }
  return "";
}

// The campaign database's size before the merge (0 when there is none yet): the merge slows as
// the database grows (planning::merge_seconds).
double database_bytes(const std::filesystem::path& database) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(database, ec);
  return ec ? 0.0 : static_cast<double>(bytes);
}

void print_merge(const runner::FolderMergeReport& m, std::size_t campaign_runs, double seconds) {
  std::cerr << "spinshear run: " << m.database.string() << " holds " << m.runs_in_database
            << " complete " << (m.runs_in_database == 1 ? "run" : "runs");
  if (m.merged > 0)
    std::cerr << " (" << m.merged << " merged now, in " << schema::duration_text(seconds) << ")";
  if (m.runs_in_database != campaign_runs) std::cerr << "; the campaign has " << campaign_runs;
  std::cerr << "\n";
  for (const auto& [id, message] : m.errors)
    std::cerr << "spinshear run: cannot merge run " << id << ": " << message << "\n";
}

// Whether this call merges: the campaign's `merge` key, unless --merge or --no-merge says.
bool merges(const RunOptions& o, const runner::Campaign& campaign) {
  return o.merge || (campaign.merge && !o.no_merge);
}

// Without a merge the analysis reads the folder. What the merge would cost, for SQL across runs:
// the complete stores' bytes again, and a little more, since the merged rows' keys carry their
// run (the seventh fast study's 12.6 GB of stores merged into 13.0 GB; as the bytes of a
// collision row, planning::kMergedBytesPerCollision), in planning::merge_seconds.
void print_not_merged(const RunOptions& o, const runner::Campaign& campaign,
                      const runner::CampaignDir& dir) {
  std::size_t stores = 0;
  double bytes = 0;
  for (const auto& run : campaign.runs)
    if (runner::inspect_run(dir, run).state == runner::RunState::complete) {
      const double store = database_bytes(dir.store(run.id()));
      stores += store > 0;
      bytes += store;
    }
  const double database = database_bytes(dir.campaign_db());
  const double merged = bytes * planning::kMergedBytesPerCollision / planning::kBytesPerCollision;
  std::cerr << "spinshear run: the run stores are not merged ("
            << (o.no_merge ? "--no-merge" : "merge = false in " + o.file) << "): tables, fit, "
            << "report, export and status read " << dir.root().string() << " as it is";
  if (database > 0)
    std::cerr << "; " << dir.campaign_db().string()
              << " holds an earlier merge and was not brought up to date";
  std::cerr << "\nspinshear run: for SQL across runs, `spinshear merge "
            << runner::shell_quote(dir.root().string()) << "` copies the " << stores << " complete "
            << (stores == 1 ? "store (" : "stores (") << schema::memory_text(bytes) << ") into "
            << dir.campaign_db().string() << ": about " << schema::memory_text(merged)
            << " more on disk, in about "
            << schema::duration_text(planning::merge_seconds(merged, stores, database))
            << " (`merge --prune` then removes the stores)\n";
}

int run_locally(const RunOptions& o, const runner::Campaign& campaign,
                const runner::CampaignDir& dir, const std::vector<runner::RunStatus>& statuses) {
  const Census before = census(statuses);
  const std::size_t total = campaign.runs.size();
  const std::size_t to_run = total - before.complete - (o.skip_failed ? before.failed : 0);
  const std::size_t jobs = o.jobs > 0 ? o.jobs : runner::available_cpus();
  if (o.dry_run) {
    std::cout << "campaign " << campaign.name << " (" << campaign.file << ") in "
              << dir.root().string() << ": " << before.line(total) << "\n";
    for (std::size_t i = 0; i < total; ++i)
      std::cout << campaign.runs[i].id() << "  " << what_would_happen(statuses[i], o.skip_failed)
                << "  (" << runner::describe(campaign.runs[i], runner::varying_parameters(campaign))
                << ")\n";
    std::cout << "would run " << to_run << (to_run == 1 ? " run" : " runs") << ", " << jobs
              << " at a time, each as: spinshear run-one " << runner::shell_quote(o.file)
              << " --dir " << runner::shell_quote(dir.root().string()) << " --run ID\n";
    return 0;
  }
  dir.create();
  dir.remember_campaign(o.file);
  if (to_run == 0) {
    std::cerr << "spinshear run: campaign " << campaign.name << ": all " << total
              << (total == 1 ? " run is" : " runs are") << " complete in " << dir.root().string()
              << (o.skip_failed && before.failed ? " or failed (--skip-failed)" : "")
              << "; nothing to run\n";
    if (!merges(o, campaign)) {
      print_not_merged(o, campaign, dir);
      return before.failed > 0 ? 1 : 0;
    }
    const auto merge_start = std::chrono::steady_clock::now();
    const auto merged = runner::merge_runs(
        dir, dir.campaign_db(),
        {.on_progress = o.quiet ? nullptr : runner::merge_progress_on_stderr("spinshear run")});
    print_merge(
        merged, total,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - merge_start).count());
    return before.failed > 0 || !merged.errors.empty() ? 1 : 0;
  }
  if (!o.quiet)
    std::cerr << "spinshear run: campaign " << campaign.name << " in " << dir.root().string()
              << ": " << before.line(total) << "; running " << to_run << ", "
              << std::min(jobs, to_run) << " at a time\n";

  runner::LocalOptions options;
  options.jobs = jobs;
  options.threads_per_run = o.threads_per_run;
  options.retry_failed = !o.skip_failed;
  options.progress_seconds = o.progress_seconds;
  if (!o.executable.empty()) options.executable = o.executable;
  options.campaign_file = o.file;
  // The ETA's estimates: the plan's cost model, from a short calibration (a fifth of a second),
  // and the merge of the runs this call completes.
  std::optional<planning::CostModel> cost;
  const bool merging_now = merges(o, campaign);
  if (!o.quiet) {
    std::vector<const runner::PlannedRun*> merging;
    for (std::size_t i = 0; i < total; ++i)
      if (statuses[i].state != runner::RunState::complete) merging.push_back(&campaign.runs[i]);
    if (merging_now)
      options.merge_seconds =
          planning::estimate_merge_seconds(merging, database_bytes(dir.campaign_db()));
    try {
      cost.emplace(planning::calibrate(campaign, planning::CalibrationOptions{0.2}));
      options.estimated_seconds = [&cost](const runner::PlannedRun& run) {
        return cost->seconds(run);
      };
    } catch (const std::exception& e) {
      std::cerr << "spinshear run: no cost estimate for the ETA (" << e.what()
                << "); it follows once runs have made progress\n";
    }
  }
  runner::StopOnSignals signals;
  options.stop_requested = [] { return runner::StopOnSignals::requested(); };
  const bool quiet = o.quiet;
  const auto varying = runner::varying_parameters(campaign);
  options.on_event = [quiet, &varying](const runner::LocalEvent& e) {
    using Kind = runner::LocalEvent::Kind;
    const std::string id = e.run->id();
    switch (e.kind) {
      case Kind::started:
        if (quiet) return;
        std::cerr << "run " << id << " (" << runner::describe(*e.run, varying) << "): "
                  << (e.from_step > 0 ? "resuming from step " + std::to_string(e.from_step) +
                                            " (strain " + strain_text(*e.run, e.from_step) + ")"
                                      : std::string("started"))
                  << (e.threads > 1 ? " on " + std::to_string(e.threads) + " threads" : "") << "\n";
        return;
      case Kind::completed:
        if (quiet) return;
        std::cerr << "run " << id << ": complete in " << schema::duration_text(e.seconds) << "\n";
        return;
      case Kind::failed:
        std::cerr << "run " << id << " (" << runner::describe(*e.run, varying) << "): FAILED after "
                  << schema::duration_text(e.seconds) << ": " << e.message << "\n";
        return;
      case Kind::interrupted:
        std::cerr << "run " << id << ": stopped; " << e.message << "\n";
        return;
      case Kind::waiting:
        if (quiet) return;
        std::cerr << "run " << id << " is being run by " << e.message << ": waiting for it\n";
        return;
      case Kind::done_elsewhere:
        if (quiet) return;
        std::cerr << "run " << id << ": completed by another process\n";
        return;
      case Kind::failed_elsewhere:
        std::cerr << "run " << id << " (" << runner::describe(*e.run, varying)
                  << "): FAILED in another process: " << e.message << "\n";
        return;
    }
  };
  options.on_progress = [quiet](const runner::LocalProgress& p) {
    if (quiet) return;
    std::string line = "[" + schema::duration_text(p.elapsed_seconds) + "] " +
                       std::to_string(p.complete) + "/" + std::to_string(p.total) + " done";
    if (p.failed) line += ", " + std::to_string(p.failed) + " failed";
    line += ", " + std::to_string(p.running.size()) + " running";
    if (p.queued) line += ", " + std::to_string(p.queued) + " queued";
    if (p.waiting) line += ", " + std::to_string(p.waiting) + " held by other processes";
    for (std::size_t k = 0; k < p.running.size(); ++k) {
      const auto& r = p.running[k];
      line += (k == 0 ? ": " : "; ") + r.run->id() + " strain " + strain_text(*r.run, r.step) +
              "/" + strain_text(*r.run, r.total_steps) + " at " + rate_text(r.steps_per_second());
    }
    line +=
        "; ETA " + (p.eta_seconds >= 0 ? schema::duration_text(p.eta_seconds) : std::string("?"));
    if (p.eta_seconds >= 0 && p.eta_merge_seconds > 0)
      line += " (the merge " + schema::duration_text(p.eta_merge_seconds) + " of it)";
    std::cerr << line << "\n";
  };

  const runner::LocalReport report = runner::run_local(campaign, dir, options);
  const auto merge_start = std::chrono::steady_clock::now();
  const auto merged =
      merging_now ? runner::merge_runs(
                        dir, dir.campaign_db(),
                        {.on_progress =
                             o.quiet ? nullptr : runner::merge_progress_on_stderr("spinshear run")})
                  : runner::FolderMergeReport{};
  const double merge_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - merge_start).count();
  std::cerr << "spinshear run: campaign " << campaign.name << ": "
            << report.already_complete + report.completed << " of " << total << " runs complete ("
            << report.completed << " now, " << report.already_complete << " before)";
  if (report.failed) std::cerr << ", " << report.failed << " failed";
  if (report.skipped_failed)
    std::cerr << ", " << report.skipped_failed << " failed before and skipped";
  if (report.interrupted) std::cerr << ", " << report.interrupted << " interrupted";
  std::cerr << " in " << schema::duration_text(report.seconds) << "\n";
  if (merging_now)
    print_merge(merged, total, merge_seconds);
  else
    print_not_merged(o, campaign, dir);
  if (!report.failures.empty()) {
    std::cerr << "failed runs (`spinshear status " << dir.root().string()
              << "` shows every run; fix the campaign and run again: complete runs are not "
                 "repeated):\n";
    for (const auto& [id, message] : report.failures)
      std::cerr << "  " << id << ": " << message << "\n";
  }
  if (report.stopped)
    std::cerr << "spinshear run: stopped by a signal; the interrupted runs keep their "
                 "checkpoints: run the same command again to continue\n";
  if (report.stopped) return 128 + runner::StopOnSignals::signal();
  return report.all_complete() && merged.errors.empty() ? 0 : 1;
}

int run_on_slurm(const RunOptions& o, const runner::Campaign& campaign,
                 const runner::CampaignDir& dir, const std::vector<runner::RunStatus>& statuses) {
  const Census before = census(statuses);
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < campaign.runs.size(); ++i) {
    const auto state = statuses[i].state;
    if (state == runner::RunState::complete || state == runner::RunState::running) continue;
    if (state == runner::RunState::failed && o.skip_failed) continue;
    ids.push_back(campaign.runs[i].id());
  }
  const std::size_t total = campaign.runs.size();
  std::cerr << "spinshear run: campaign " << campaign.name << " in " << dir.root().string() << ": "
            << before.line(total) << "\n";
  if (ids.empty()) {
    std::cerr << "spinshear run: nothing to submit"
              << (before.running ? " (the runs not complete are being run by other processes)" : "")
              << "\n";
    return before.complete == total ? 0 : 1;
  }
  runner::SlurmOptions options;
  options.sbatch_args = o.sbatch_args;
  // --time and --mem of the scripts: the plan's estimates of the slowest run (a short
  // calibration on this machine) and of the merge (slurm_backend.hpp: the margins).
  try {
    const planning::CostModel cost =
        planning::calibrate(campaign, planning::CalibrationOptions{0.2});
    std::vector<const runner::PlannedRun*> submitted;
    for (const runner::PlannedRun& run : campaign.runs)
      if (std::find(ids.begin(), ids.end(), run.id()) != ids.end()) {
        submitted.push_back(&run);
        options.task_seconds = std::max(options.task_seconds, cost.seconds(run));
      }
    options.merge_seconds =
        planning::estimate_merge_seconds(submitted, database_bytes(dir.campaign_db()));
  } catch (const std::exception& e) {
    std::cerr << "spinshear run: no cost estimate (" << e.what()
              << "): the job scripts ask for no --time; give one with --sbatch-arg=--time=...\n";
  }
  options.max_parallel = o.max_parallel;
  options.merge_job = !o.no_merge_job && merges(o, campaign);
  if (!o.executable.empty()) options.executable = o.executable;
  // The scripts first: a name or a path they cannot hold is refused before a folder is made.
  try {
    runner::slurm_scripts(campaign, dir, ids, options, runner::next_submission_folder(dir));
  } catch (const runner::ScriptTextError& e) {
    throw UsageError(std::string(e.what()) + "; nothing was submitted");
  }
  if (o.dry_run) {
    const auto folder = runner::next_submission_folder(dir);
    const auto s = runner::slurm_scripts(campaign, dir, ids, options, folder);
    std::cout << "# " << (s.folder / "array.sh").string() << "\n" << s.array_script << "\n";
    if (options.merge_job)
      std::cout << "# " << (s.folder / "merge.sh").string() << "\n" << s.merge_script << "\n";
    std::cout << "# submitted (without --dry-run) as\n"
              << "sbatch --parsable " << (s.folder / "array.sh").string() << "\n";
    if (options.merge_job)
      std::cout << "sbatch --parsable --dependency=afterany:<array job> "
                << (s.folder / "merge.sh").string() << "\n";
    return 0;
  }
  dir.create();
  dir.remember_campaign(o.file);
  const auto s = runner::submit_slurm(campaign, o.file, dir, ids, options);
  std::cerr << "spinshear run: submitted job array " << s.array_job << " (" << ids.size()
            << (ids.size() == 1 ? " task" : " tasks");
  if (options.max_parallel > 0) std::cerr << ", at most " << options.max_parallel << " at a time";
  std::cerr << ")";
  if (!s.merge_job.empty())
    std::cerr << " and merge job " << s.merge_job << " after it (into "
              << dir.campaign_db().string() << ")";
  std::cerr << "; scripts and task output in " << s.folder.string() << "\n"
            << "follow it with: spinshear status " << runner::shell_quote(dir.root().string())
            << "\n";
  std::cout << s.array_job << std::endl;  // before waiting: scripts read the id at once
  if (!o.wait) return 0;
  const runner::JobState end =
      runner::wait_for_job(s.merge_job, 2.0, [&s](const runner::JobState& state) {
        std::cerr << "spinshear run: merge job " << s.merge_job << " " << state.state
                  << (state.reason.empty() ? "" : " (" + state.reason + ")") << "\n";
      });
  const int code =
      end.state == "COMPLETED" ? end.exit_code : (end.exit_code != 0 ? end.exit_code : 1);
  std::cerr << "spinshear run: merge job " << s.merge_job << " ended " << end.state << ", exit "
            << end.exit_code << "; `spinshear status " << runner::shell_quote(dir.root().string())
            << "` shows every run\n";
  return code;
}

void run_run(const RunOptions& o) {
  if (o.backend != "local" && o.backend != "slurm")
    throw CLI::ValidationError("--backend", "must be local or slurm, got '" + o.backend + "'");
  if (o.backend == "slurm" && o.jobs > 0)
    throw CLI::ValidationError("--jobs",
                               "is for the local backend; with --backend slurm, "
                               "--max-parallel limits the tasks running at a time");
  if (o.backend == "local" && (!o.sbatch_args.empty() || o.no_merge_job || o.wait))
    throw CLI::ValidationError("--sbatch-arg",
                               "--sbatch-arg, --no-merge-job and --wait need --backend slurm");
  if (o.wait && (o.no_merge_job || o.no_merge))
    throw CLI::ValidationError(
        "--wait", "waits for the merge job: it cannot go with --no-merge-job or --no-merge");
  runner::Campaign campaign = load_or_exit(o.file);
  if (o.wait && !merges(o, campaign))
    throw CLI::ValidationError("--wait", "waits for the merge job, and " + o.file +
                                             " says merge = false (add --merge to merge)");
  if (!o.quiet)
    for (const auto& w : campaign.warnings) std::cerr << "spinshear run: warning: " << w << "\n";
  const runner::CampaignDir dir(o.dir.empty() ? runner::default_dir(o.file)
                                              : std::filesystem::path(o.dir));
  for (const auto& notice : runner::adopt_stored_runs(dir, campaign, !o.dry_run))
    if (!o.quiet) std::cerr << "spinshear run: " << notice << "\n";
  std::vector<runner::RunStatus> statuses;
  for (const auto& run : campaign.runs) statuses.push_back(runner::inspect_run(dir, run));
  // Runs that grow, and pruned runs that would have to grow and are redone: say so.
  for (const auto& s : statuses)
    if (!o.quiet && !s.window.empty() &&
        (s.state == runner::RunState::grows || s.state == runner::RunState::never_started))
      std::cerr << "spinshear run: run " << s.id << ": " << s.reason() << "\n";
  const int code = o.backend == "local" ? run_locally(o, campaign, dir, statuses)
                                        : run_on_slurm(o, campaign, dir, statuses);
  if (code != 0) throw CLI::RuntimeError(code);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run every pending run of a campaign: skips complete runs, resumes interrupted ones from "
      "their checkpoints, goes on past failures, then merges the complete runs into "
      "DIR/campaign.sqlite unless the campaign says merge = false (exit status 0 only when "
      "every run is complete)");
  cmd->add_option("file", options->file, "campaign file (TOML, see docs/campaigns.md)")
      ->required()
      ->check(regular_file);
  cmd->add_option("--dir", options->dir,
                  "the campaign's folder (default: the file's name with .runs instead of .toml, "
                  "beside it; see docs/slurm.md)")
      ->check(non_empty);
  cmd->add_option("--backend", options->backend,
                  "local: child processes on this machine; slurm: an sbatch job array")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "slurm"}));
  cmd->add_option("--jobs,-j", options->jobs,
                  "local: runs at a time (default: the CPUs this process may use)")
      ->check(count_range(1, 4096));
  cmd->add_option("--threads-per-run", options->threads_per_run,
                  "local: engine threads of every run (default: each run its share of the free "
                  "cores, so fewer runs than cores still fill the machine; a run's own `threads` "
                  "is the least it gets)")
      ->check(count_range(1, 256));
  cmd->add_flag("--dry-run", options->dry_run,
                "say what would run (local) or print the job scripts (slurm); runs and submits "
                "nothing");
  cmd->add_flag("--skip-failed", options->skip_failed,
                "do not retry the runs whose last attempt failed (they are retried by default)");
  cmd->add_flag("--quiet,-q", options->quiet, "print only failures and the final summary");
  cmd->add_option("--progress-seconds", options->progress_seconds,
                  "local: seconds between progress lines on stderr")
      ->capture_default_str()
      ->check(finite_range(0.1, 3600.0));
  cmd->add_option("--max-parallel", options->max_parallel,
                  "slurm: array tasks running at a time (the %M of --array=0-K%M; 0: no limit)")
      ->capture_default_str()
      ->check(count_range(0, 1000000));
  cmd->add_option("--sbatch-arg", options->sbatch_args,
                  "slurm: an sbatch option for the array and the merge job, e.g. "
                  "--sbatch-arg=--partition=short --sbatch-arg=--time=02:00:00 (repeatable)")
      ->allow_extra_args(false)
      ->check(non_empty);
  CLI::Option* merge = cmd->add_flag(
      "--merge", options->merge,
      "merge the complete runs into DIR/campaign.sqlite at the end even if the campaign says "
      "merge = false");
  cmd->add_flag("--no-merge", options->no_merge,
                "do not merge (tables, fit, report, export and status read DIR; `spinshear merge "
                "DIR` merges later for SQL across runs)")
      ->excludes(merge);
  cmd->add_flag("--no-merge-job", options->no_merge_job,
                "slurm: do not submit the merge job; run `spinshear merge DIR` yourself");
  cmd->add_flag("--wait", options->wait,
                "slurm: wait for the merge job to end and exit with its status (polls the "
                "scheduler every 2 s)");
  cmd->add_option("--spinshear", options->executable,
                  "the spinshear executable the children or tasks run (default: this one)")
      ->check(executable_file);
  cmd->callback([options]() { run_run(*options); });
}

}  // namespace spinshear::apps
