#include "spinshear/runner/run_one.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <system_error>

#include "spinshear/engine/scene.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

using schema::significant;

namespace {

// execute_run marks a run failed when the scene cannot be set up or the engine fails while
// stepping; a checkpoint that cannot be restored is refused without that mark and would stay
// 'running' in its store, which reads as "interrupted". Mark it here, keeping a message that
// execute_run already stored.
void mark_failed(const fs::path& store_path, const std::string& id, const std::string& message) {
  if (!fs::exists(store_path)) return;
  try {
    schema::Store store(store_path, {.create = false});
    schema::Statement update = store.prepare(
        "UPDATE runs SET status = ?3, error = ?2 WHERE run_id = ?1 AND status IN (?4, ?5)");
    update.bind(1, std::string_view(id)).bind(2, std::string_view(message));
    update.bind(3, schema::to_string(schema::RunStatus::failed))
        .bind(4, schema::to_string(schema::RunStatus::running))
        .bind(5, schema::to_string(schema::RunStatus::interrupted));
    update.run();
  } catch (const std::exception&) {
    // A store that cannot be written (full disk, not a store) keeps its state; failed.txt
    // carries the message.
  }
}

}  // namespace

std::string describe(const PlannedRun& run, const std::vector<const schema::Parameter*>& also) {
  const auto& s = run.spec.scene;
  std::string text = "nu = " + significant(s.nu, 6) + ", mu = " + significant(s.mu, 6) +
                     ", gamma_dot = " + significant(s.gamma_dot, 6);
  const double scaled = run.spec.tau_scaled();
  if (run.spec.torque_form == schema::TorqueForm::tau_scaled && std::isfinite(scaled))
    text += ", tau/gamma_dot^2 = " + significant(scaled, 6);
  else
    text += ", tau = " + significant(s.tau, 6);
  text += ", L = " + significant(s.box, 6);
  for (const schema::Parameter* p : also) text += ", " + p->name + " = " + value_text(*p, run.spec);
  text += ", replica " + std::to_string(run.spec.replica);
  return text;
}

const PlannedRun& find_run(const Campaign& campaign, const std::string& id) {
  for (const auto& run : campaign.runs)
    if (run.id() == id) return run;
  throw RunnerError("campaign " + campaign.file + " has no run " + id + " (it has " +
                    std::to_string(campaign.runs.size()) + " runs; `spinshear plan " +
                    campaign.file +
                    "` lists their ids; was the file changed since the run was listed?)");
}

const PlannedRun& find_run(const Campaign& campaign, std::size_t index) {
  if (index >= campaign.runs.size())
    throw RunnerError("campaign " + campaign.file + " has " + std::to_string(campaign.runs.size()) +
                      " runs, numbered 0 to " + std::to_string(campaign.runs.size() - 1) +
                      " in the order of `spinshear plan`; there is no run " +
                      std::to_string(index));
  return campaign.runs[index];
}

RunOneResult run_one(const CampaignDir& dir, const PlannedRun& run,
                     runner::ExecuteOptions options) {
  RunOneResult result;
  result.id = run.id();
  dir.prepare_run(run);
  std::optional<RunLock> lock = RunLock::try_acquire(dir.lock_file(result.id));
  if (!lock) {
    result.outcome = RunOneOutcome::locked;
    result.message = lock_holder(dir.lock_file(result.id)).value_or("another process");
    return result;
  }
  lock->describe_holder();
  std::error_code ec;
  fs::remove(dir.failure_file(result.id), ec);
  // A pruned run that runs again (it cannot grow) starts over in a store of its own.
  fs::remove(dir.pruned_file(result.id), ec);
  if (options.checkpoint_every_steps == 0) {
    options.checkpoint_every_steps = run.checkpoint_every_steps;
    options.checkpoint_seconds = run.checkpoint_seconds;
  }
  // The step reached, about once a second, into the lock file: status shows it between checkpoints.
  auto last_report = std::chrono::steady_clock::now();
  options.on_progress = [&lock, &last_report,
                         user = options.on_progress](const runner::RunProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report >= std::chrono::seconds(1)) {
      last_report = now;
      lock->describe_holder(p.step, schema::progress_text(p.target));
    }
    if (user) user(p);
  };

  const fs::path store = dir.store(result.id);
  if (fs::is_symlink(store, ec)) {
    // A store in a campaign folder is the run's own file: a link could point at any store.
    result.outcome = RunOneOutcome::failed;
    result.message = store.string() +
                     " is a symbolic link: a run's store is a file of its own in its folder, "
                     "never written through a link; remove the link to run it";
    try {
      write_file_atomically(dir.failure_file(result.id), result.message + "\n");
    } catch (const RunnerError&) {
    }
    return result;
  }
  try {
    result.run = runner::execute_run(run.spec, store, options);
    switch (result.run.outcome) {
      case runner::RunOutcome::completed:
        result.outcome = RunOneOutcome::completed;
        break;
      case runner::RunOutcome::already_complete:
        result.outcome = RunOneOutcome::already_complete;
        break;
      case runner::RunOutcome::interrupted:
        result.outcome = RunOneOutcome::interrupted;
        break;
    }
    return result;
  } catch (const engine::SceneError& e) {
    result.message = "invalid " + e.key() + ": " + e.what();
  } catch (const std::exception& e) {
    result.message = e.what();
  }
  result.outcome = RunOneOutcome::failed;
  mark_failed(store, result.id, result.message);
  try {
    write_file_atomically(dir.failure_file(result.id), result.message + "\n");
  } catch (const RunnerError&) {
    // The message is still returned (and printed to the run's log by run-one).
  }
  return result;
}

}  // namespace spinshear::runner
