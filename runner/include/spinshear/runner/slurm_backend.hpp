#pragma once
// The Slurm backend: one job array whose task K runs `spinshear run-one` for the K-th pending
// run, and a merge job that depends on it (afterany), submitted with sbatch. Each submission
// keeps its scripts, task output and job ids in DIR/slurm/<n>/, and `status` reads the
// scheduler's view of its tasks (squeue) beside the stores' (docs/slurm.md).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"

namespace spinshear::runner {

/// The margins of the limits the scripts ask for: the slowest run's estimated time (the plan's
/// cost model, measured on the submitting machine; a compute node may be slower or shared) times
/// kSlurmTimeMargin, at least kSlurmMinimumSeconds (a short run's start-up and a busy file
/// system); the largest run's estimated memory (schema::estimate_memory) times
/// kSlurmMemoryMargin. An --sbatch-arg with --time (-t) or --mem (--mem-per-cpu, --mem-per-gpu)
/// replaces the script's own.
inline constexpr double kSlurmTimeMargin = 3.0;
inline constexpr double kSlurmMinimumSeconds = 600.0;
inline constexpr double kSlurmMemoryMargin = 2.0;

struct SlurmOptions {
  std::vector<std::string> sbatch_args;  ///< passed through as #SBATCH lines (--partition=...)
  /// The plan's estimate of the slowest run's wall-clock seconds (CostModel::seconds); > 0: the
  /// array asks for --time with the margin above. 0: no estimate, no --time.
  double task_seconds = 0;
  /// The merge's estimated seconds (planning::estimate_merge_seconds); > 0: the merge job asks
  /// for --time with the same margin.
  double merge_seconds = 0;
  std::size_t max_parallel = 50;     ///< array throttle %M; 0: no limit
  std::filesystem::path executable;  ///< spinshear on the compute nodes; empty: this one
  bool merge_job = true;             ///< submit `spinshear merge DIR` after the array
  std::string sbatch = "sbatch";
};

/// One submission's files and jobs.
struct SlurmSubmission {
  std::filesystem::path folder;      ///< DIR/slurm/<n>
  std::vector<std::string> run_ids;  ///< run of array index K is run_ids[K]
  std::string array_script, merge_script;
  std::string array_job, merge_job;  ///< job ids (empty before submission)
};

/// A name or a path that cannot go into a job script: it holds a control character (a line
/// break would end the line it is on and make the rest a command of its own). what() names it;
/// nothing was written or submitted.
class ScriptTextError : public RunnerError {
 public:
  using RunnerError::RunnerError;
};

/// The scripts of a submission of `run_ids` (written to `folder` by submit_slurm); printed by
/// `run --backend slurm --dry-run`. Every name and path in them is quoted (for bash, and for
/// sbatch in the #SBATCH lines); one with a control character is refused (ScriptTextError).
SlurmSubmission slurm_scripts(const Campaign& campaign, const CampaignDir& dir,
                              const std::vector<std::string>& run_ids, const SlurmOptions& options,
                              const std::filesystem::path& folder);
/// The next free DIR/slurm/<n> (not created).
std::filesystem::path next_submission_folder(const CampaignDir& dir);

/// Writes the scripts into a new DIR/slurm/<n>, copies the campaign file beside them (the tasks
/// read that copy, so editing the file after submitting changes no task), submits the array
/// with `sbatch --parsable` and the merge job with `--dependency=afterany:<array job>`, and
/// records the job ids in the folder and in DIR/slurm/submissions.txt. Throws RunnerError with
/// sbatch's message when sbatch fails.
SlurmSubmission submit_slurm(const Campaign& campaign, const std::filesystem::path& campaign_file,
                             const CampaignDir& dir, const std::vector<std::string>& run_ids,
                             const SlurmOptions& options);

/// What the scheduler says about one run's latest task.
struct SchedulerTask {
  std::string job;     ///< "<array job>_<index>"
  std::string state;   ///< PENDING, RUNNING, COMPLETED, FAILED, TIMEOUT, ... or "unknown"
  std::string reason;  ///< squeue's reason (Resources, Priority, Dependency, NonZeroExitCode)
};

struct SchedulerView {
  std::map<std::string, SchedulerTask> tasks;  ///< by run id, of the latest submission of each
  std::vector<std::string> merge_jobs;         ///< "job STATE" of the merge jobs
  std::vector<std::string> problems;           ///< squeue failures, forgotten jobs
  bool any_submission = false;
};

/// Reads DIR/slurm/submissions.txt and asks the accounting (`sacct -X -j JOBS`), which
/// remembers tasks after they left the queue, and squeue (`squeue -h -r -t all -j JOBS`), whose
/// view of the queue wins, about their jobs. Without accounting (no sacct, or a cluster that
/// keeps none) squeue alone answers. Never throws: what cannot be learnt is in `problems`.
SchedulerView scheduler_view(const CampaignDir& dir);

/// One job's (or array task's) state as the scheduler reports it.
struct JobState {
  std::string state;   ///< PENDING, RUNNING, COMPLETED, FAILED, ...
  std::string reason;  ///< why it waits or how it ended ("exit code 3:0"); empty: none
  int exit_code = 0;
  bool from_accounting = false;
};

/// sacct's states of JOBS (a comma-separated list) by (job, array index or "N/A"); empty when
/// the cluster keeps no accounting. Failures other than "no accounting" go to `problems`.
std::map<std::pair<std::string, std::string>, JobState> accounting_states(
    const std::string& jobs, std::vector<std::string>& problems);

/// Polls the scheduler every `poll_seconds` until `job` (not an array) has ended and returns
/// its final state; `on_change` sees every new state. Throws RunnerError when the scheduler
/// does not know the job.
JobState wait_for_job(const std::string& job, double poll_seconds,
                      const std::function<void(const JobState&)>& on_change = {});

}  // namespace spinshear::runner
