#pragma once
// The local backend: a pool of `spinshear run-one` child processes, as many at a time as asked
// (default: the CPUs this process may use), so that a crash of one run takes down no other.
// Runs another process holds (a second `spinshear run` on the same folder, a Slurm task) are
// waited for, not run twice; when such a process dies, its runs are taken over and resumed.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"

namespace spinshear::runner {

/// What happened to one run, as it happens.
struct LocalEvent {
  enum class Kind {
    started,           ///< a child started the run (from_step > 0: resuming)
    completed,         ///< the child finished it
    failed,            ///< the child failed (message), or died (message says how)
    interrupted,       ///< stopped on request with a checkpoint
    waiting,           ///< another process runs it (message: who); waited for
    done_elsewhere,    ///< ... and it finished there
    failed_elsewhere,  ///< ... and it failed there (message)
  };
  Kind kind = Kind::started;
  const PlannedRun* run = nullptr;
  std::string message;
  std::uint64_t from_step = 0;
  double seconds = 0;    ///< wall clock of the child (completed, failed, interrupted)
  unsigned threads = 1;  ///< engine threads the child was given (started)
};

/// A run in progress, for the progress line.
struct RunningRun {
  const PlannedRun* run = nullptr;
  std::uint64_t step = 0, first_step = 0, total_steps = 0;
  double seconds = 0;  ///< since the child started
  double steps_per_second() const {
    return seconds > 0 ? static_cast<double>(step - first_step) / seconds : 0;
  }
};

struct LocalProgress {
  std::size_t total = 0;     ///< runs of the campaign
  std::size_t complete = 0;  ///< complete now (before this call or since)
  std::size_t failed = 0;    ///< failed in this call
  std::size_t waiting = 0;   ///< held by other processes
  std::size_t queued = 0;    ///< not started yet
  std::vector<RunningRun> running;
  double elapsed_seconds = 0;
  double eta_seconds = -1;       ///< < 0 while unknown: see eta_seconds, merge included
  double eta_merge_seconds = 0;  ///< the merge's share of eta_seconds
};

/// The engine threads a run started now is given: the free cores (those the running runs do not
/// use) shared among this run and the others that can start with it (at most `jobs` at a time),
/// at least 1 and at least the run's own `threads`, and no more than the engine can use for the
/// run's size (N / particles_per_thread).
unsigned run_threads(const PlannedRun& run, std::size_t cores, std::size_t threads_in_use,
                     std::size_t starting_now);

/// Seconds until `jobs` workers have done the work: each running run's remaining seconds, then
/// the queued runs' estimated seconds, in queue order, each on the worker that frees first. When
/// the work divides evenly this is (remaining of the running + the queued) / jobs; a last run
/// alone is not shared.
double finish_seconds(std::vector<double> running_remaining, const std::vector<double>& queued,
                      std::size_t jobs);

/// The ETA: the runs' finish_seconds, then the merge of the campaign database, which starts
/// when the last run ends and takes `merge_seconds` (LocalOptions::merge_seconds) scaled like
/// the runs' estimates by `scale` (the seconds the work so far took per second of its estimate:
/// a loaded machine merges slower too), never below 1.
double eta_seconds(std::vector<double> running_remaining, const std::vector<double>& queued,
                   std::size_t jobs, double merge_seconds, double scale);

struct LocalOptions {
  std::size_t jobs = 0;  ///< processes at a time; 0: available_cpus()
  /// Engine threads of each run. 0: each run its share of the free cores (run_threads), so
  /// that fewer runs than cores still fill the machine; k > 0: k for every run.
  unsigned threads_per_run = 0;
  std::size_t cores = 0;                ///< the cores to share; 0: available_cpus()
  std::filesystem::path executable;     ///< the spinshear binary; empty: this one
  std::filesystem::path campaign_file;  ///< given to run-one; empty: the campaign's own file
  bool retry_failed = true;             ///< run again the runs whose last attempt failed
  double progress_seconds = 2.0;        ///< between on_progress calls
  /// A run's estimated wall-clock seconds on one core (the plan's cost model, CostModel::seconds),
  /// for the ETA. The estimates are scaled by how long the work done so far took against its
  /// estimate, and a running run's remaining time is taken from its own speed. Empty: the
  /// particle-steps stand in, and the ETA is unknown until some work is done.
  std::function<double(const PlannedRun&)> estimated_seconds;
  /// The estimated seconds of the merge that follows the runs (planning::estimate_merge_seconds),
  /// the last phase of the ETA; 0: none counted.
  double merge_seconds = 0;
  double poll_seconds = 0.5;             ///< between looks at runs held by other processes
  std::function<bool()> stop_requested;  ///< true: SIGTERM the children (they checkpoint), stop
  std::function<void(const LocalEvent&)> on_event;
  std::function<void(const LocalProgress&)> on_progress;
};

struct LocalReport {
  std::size_t total = 0;
  std::size_t already_complete = 0;  ///< complete before the call: not run again
  std::size_t completed = 0;         ///< completed in this call (here or by another process)
  std::size_t failed = 0;            ///< failed in this call (here or by another process)
  std::size_t skipped_failed = 0;    ///< failed before and not retried (retry_failed = false)
  std::size_t interrupted = 0;       ///< stopped on request, or not started because of it
  bool stopped = false;              ///< stop_requested ended the call early
  std::vector<std::pair<std::string, std::string>> failures;  ///< (id, message)
  double seconds = 0;
  bool all_complete() const { return already_complete + completed == total; }
};

/// Runs every run of `campaign` that is not complete in `dir`, `jobs` at a time, each in a
/// child `spinshear run-one` process whose stderr goes to the run's log.txt. Returns when every
/// run is complete or failed (or stop_requested). Throws RunnerError when a child cannot be
/// started.
LocalReport run_local(const Campaign& campaign, const CampaignDir& dir,
                      const LocalOptions& options);

/// Exit codes of `spinshear run-one`.
inline constexpr int kRunOneFailed = 1;
inline constexpr int kRunOneUsage = 2;
inline constexpr int kRunOneInterrupted = 4;
inline constexpr int kRunOneLocked = 75;  ///< EX_TEMPFAIL: another process runs it

}  // namespace spinshear::runner
