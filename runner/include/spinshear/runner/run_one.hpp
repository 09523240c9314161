#pragma once
// One run of a campaign in its folder: the work of `spinshear run-one`, which both backends
// start (a child process of `spinshear run`, or a Slurm array task). It takes the run's lock,
// so no other process runs it at the same time, and resumes the run from its checkpoint.
#include <cstdint>
#include <string>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/execute_run.hpp"

namespace spinshear::runner {

enum class RunOneOutcome {
  completed,         ///< ran (or finished) to the end in this call
  already_complete,  ///< the store held the complete run: nothing was run
  interrupted,       ///< stopped on request with a checkpoint: run again to continue
  locked,            ///< another process holds the run's lock: nothing was done
  failed,            ///< the run failed; its store and failed.txt say why
};

struct RunOneResult {
  RunOneOutcome outcome = RunOneOutcome::completed;
  std::string id;
  std::string message;    ///< the failure, or who holds the lock
  runner::RunResult run;  ///< set when the run completed, was complete or was interrupted
};

/// Runs `run` in `dir` (DIR/runs/<id>/run.sqlite) with execute_run, under the run's lock. The
/// checkpoint interval comes from the run (its `checkpoint_seconds`) unless `options` sets
/// checkpoint_every_steps. A failure does not throw: it is marked in the store (also one that
/// execute_run could not mark, e.g. a scene that validates but cannot be placed), written to
/// failed.txt and returned. Throws RunnerError only when the run's folder cannot be prepared.
RunOneResult run_one(const CampaignDir& dir, const PlannedRun& run,
                     runner::ExecuteOptions options = {});

/// The run of `campaign` with id `id`, or its `index`-th run (0-based, in the order of
/// `spinshear plan`). Throws RunnerError naming the campaign file and what it holds.
const PlannedRun& find_run(const Campaign& campaign, const std::string& id);
const PlannedRun& find_run(const Campaign& campaign, std::size_t index);

/// "nu = 0.7, mu = 0.3, gamma_dot = 0.01, tau/gamma_dot^2 = 5, L = 20, replica 0", with the
/// parameters `also` names before the replica (the campaign's varying_parameters(): ", restitution
/// = 0.9").
std::string describe(const PlannedRun& run, const std::vector<const schema::Parameter*>& also = {});

}  // namespace spinshear::runner
