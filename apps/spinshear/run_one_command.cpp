// spinshear run-one: exactly one run of a campaign, in the campaign's folder, under the run's
// lock; resumes it from its checkpoint. Started by `spinshear run` (local backend, one child
// process per run) and by the Slurm job array's tasks; usable by hand.
#include <fmt/format.h>
#include <signal.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/local_backend.hpp"
#include "spinshear/runner/run_one.hpp"
#include "spinshear/runner/subprocess.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::apps {

namespace {

struct RunOneOptions {
  std::string file;
  std::string dir;
  std::string run;
  std::optional<std::size_t> index;
  bool machine_progress = false;
  bool quiet = false;
  double progress_seconds = 10.0;
  std::optional<unsigned> threads;  ///< overrides the run's own (results are the same)
  bool structure_in_line = false;   ///< samples' ψ6 and g(r) on the engine's thread
};

runner::Campaign load_or_exit(const std::string& file, const char* command) {
  try {
    return runner::load_campaign(file);
  } catch (const runner::CampaignError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.to_string() << "\n";
    std::cerr << "spinshear " << command << ": " << e.diagnostics().size()
              << (e.diagnostics().size() == 1 ? " error" : " errors") << " in " << file
              << "; nothing run\n";
    throw CLI::RuntimeError(runner::kRunOneUsage);
  }
}

void run_run_one(const RunOneOptions& o) {
  runner::Campaign campaign = load_or_exit(o.file, "run-one");
  runner::adopt_stored_runs(runner::CampaignDir(o.dir.empty() ? runner::default_dir(o.file)
                                                              : std::filesystem::path(o.dir)),
                            campaign);
  const runner::PlannedRun* planned = nullptr;
  try {
    planned = o.index ? &runner::find_run(campaign, *o.index) : &runner::find_run(campaign, o.run);
  } catch (const runner::RunnerError& e) {
    std::cerr << "spinshear run-one: " << e.what() << "\n";
    throw CLI::RuntimeError(runner::kRunOneUsage);
  }
  runner::PlannedRun threaded;
  if (o.threads || o.structure_in_line) {
    threaded = *planned;
    if (o.threads) threaded.spec.numerical.threads = *o.threads;
    if (o.structure_in_line)
      threaded.spec.protocol.structure_thread = engine::RunProtocol::StructureThread::in_line;
    planned = &threaded;
  }
  const runner::CampaignDir dir(o.dir.empty() ? runner::default_dir(o.file)
                                              : std::filesystem::path(o.dir));
  dir.create();
  const std::string id = planned->id();
  const double strain_per_step = planned->spec.scene.gamma_dot * planned->spec.scene.dt;
  if (!o.quiet)
    std::cerr << "spinshear run-one: run " << id << " of campaign " << campaign.name << " ("
              << runner::describe(*planned, runner::varying_parameters(campaign)) << ") in "
              << dir.run_dir(id).string() << "\n";

  // With --machine-progress the parent reads stdout; should it die, the run goes on (and the
  // lock keeps other runners off it) instead of ending on SIGPIPE.
  if (o.machine_progress) ::signal(SIGPIPE, SIG_IGN);
  using Clock = std::chrono::steady_clock;
  auto last = Clock::now() - std::chrono::hours(1);
  const auto started = Clock::now();
  runner::ExecuteOptions options;
  options.on_notice = [&o](const std::string& text) {
    if (!o.quiet) std::cerr << "spinshear run-one: " << text << "\n";
  };
  options.on_progress = [&](const runner::RunProgress& p) {
    const auto now = Clock::now();
    if (o.machine_progress) {
      if (p.step < p.total_steps && now - last < std::chrono::milliseconds(400)) return;
      last = now;
      fmt::print("progress {} {} {}\n", p.step, p.total_steps, p.first_step);
      std::fflush(stdout);
      return;
    }
    if (o.quiet || (p.step < p.total_steps &&
                    std::chrono::duration<double>(now - last).count() < o.progress_seconds))
      return;
    last = now;
    const double seconds = std::chrono::duration<double>(now - started).count();
    const double rate = seconds > 0 ? static_cast<double>(p.step - p.first_step) / seconds : 0.0;
    fmt::print(
        stderr, "run {}: step {}/{} ({:.1f}%), strain {:.4g}, {:.3g} steps/s, ETA {}\n", id, p.step,
        p.total_steps,
        100.0 * static_cast<double>(p.step) /
            static_cast<double>(std::max<std::uint64_t>(p.total_steps, 1)),
        strain_per_step * static_cast<double>(p.step), rate,
        rate > 0 ? schema::duration_text(static_cast<double>(p.total_steps - p.step) / rate) : "?");
  };
  runner::StopOnSignals signals;
  options.stop_requested = [] { return runner::StopOnSignals::requested(); };

  const runner::RunOneResult r = runner::run_one(dir, *planned, options);
  switch (r.outcome) {
    case runner::RunOneOutcome::completed:
      std::cerr << "spinshear run-one: run " << id << " complete: " << r.run.steps << " steps, "
                << r.run.session_steps << " in this session ("
                << schema::duration_text(r.run.session_seconds) << ", "
                << schema::significant(r.run.particle_steps_per_second, 6) << " particle-steps/s"
                << (r.run.resumed_from_step > 0
                        ? ", resumed from step " + std::to_string(r.run.resumed_from_step)
                        : std::string())
                << "); " << r.run.collisions << " collisions, " << r.run.samples << " samples in "
                << dir.store(id).string() << "\n";
      return;
    case runner::RunOneOutcome::already_complete:
      std::cerr << "spinshear run-one: run " << id << " was complete already in "
                << dir.store(id).string() << ": nothing to run\n";
      return;
    case runner::RunOneOutcome::interrupted:
      std::cerr << "spinshear run-one: run " << id << " stopped by a signal at step " << r.run.steps
                << " with a checkpoint in " << dir.store(id).string()
                << ": run it again to continue\n";
      throw CLI::RuntimeError(runner::kRunOneInterrupted);
    case runner::RunOneOutcome::locked:
      std::cerr << "spinshear run-one: run " << id << " is being run by " << r.message
                << "; nothing done here\n";
      throw CLI::RuntimeError(runner::kRunOneLocked);
    case runner::RunOneOutcome::failed:
      std::cerr << "spinshear run-one: run " << id << " failed: " << r.message << "\n";
      throw CLI::RuntimeError(runner::kRunOneFailed);
  }
}

}  // namespace

void add_run_one_command(CLI::App& app) {
  auto options = std::make_shared<RunOneOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run-one",
      "Run exactly one run of a campaign in its folder (resumes it from its checkpoint); what "
      "`spinshear run` and the Slurm array tasks start for each run");
  cmd->add_option("file", options->file, "campaign file (TOML, see docs/campaigns.md)")
      ->required()
      ->check(regular_file);
  auto* run = cmd->add_option("--run", options->run, "the run's id (as `spinshear plan` lists it)")
                  ->check(non_empty);
  auto* index = cmd->add_option("--index", options->index,
                                "the run's position in the campaign, 0-based, in the order of "
                                "`spinshear plan`")
                    ->check(count_range(0, std::numeric_limits<std::int64_t>::max()));
  run->excludes(index);
  cmd->add_option("--dir", options->dir,
                  "the campaign's folder (default: the file's name with .runs instead of .toml, "
                  "beside it)")
      ->check(non_empty);
  cmd->add_flag("--quiet", options->quiet, "print only the outcome and errors");
  cmd->add_option("--progress-seconds", options->progress_seconds,
                  "seconds between progress lines on stderr")
      ->capture_default_str()
      ->check(finite_range(0.1, 86400.0));
  cmd->add_option("--threads", options->threads,
                  "engine threads of the run, instead of the campaign's `threads` (the results "
                  "are bitwise the same; spinshear run gives each run its share of the cores)")
      ->check(count_range(1, 256));
  cmd->add_flag("--structure-in-line", options->structure_in_line,
                "compute each sample's psi6 and g(r) on the engine's thread rather than on a "
                "second one beside the steps (the results are bitwise the same; spinshear run "
                "passes it when its runs fill the cores)")
      ->group("");
  cmd->add_flag("--machine-progress", options->machine_progress,
                "print 'progress STEP TOTAL FIRST' lines on stdout (for spinshear run)")
      ->group("");
  cmd->callback([options]() {
    if (options->run.empty() && !options->index) throw CLI::RequiredError("--run ID or --index K");
    run_run_one(*options);
  });
}

}  // namespace spinshear::apps
