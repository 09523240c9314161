#pragma once
// Runs one scene into a store, resumably (the engine, the store, checkpoints and progress: the
// runner's job; the schema keeps only the store): the one function behind `spinshear simulate --db`
// and the campaign runner's `spinshear run-one`. Rerunning the same call after a crash (even
// SIGKILL) resumes from the last checkpoint, and the finished store is identical to that of an
// uninterrupted run; rerunning a complete run does nothing and returns its stored summary.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/schema/compact_store.hpp"
#include "spinshear/schema/run_spec.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

struct RunProgress {
  std::uint64_t step = 0;         ///< the simulation's step count
  std::uint64_t total_steps = 0;  ///< warm-up + window
  std::uint64_t first_step = 0;   ///< where this session started (resumed from)
  /// An error-targeted window: each target against the block estimate so far (in the window).
  std::vector<schema::TargetProgress> target;
};

struct ExecuteOptions {
  /// Checkpoint at least every this many steps (0: only by wall clock); the checkpoint is
  /// taken at the next sample boundary.
  std::uint64_t checkpoint_every_steps = 0;
  /// ... and at least every this many wall-clock seconds (0: never by wall clock).
  double checkpoint_seconds = 600.0;
  /// ... and whenever this many records came since the last one, which bounds what a rerun
  /// after a kill redoes.
  std::size_t max_buffered_records = std::size_t{1} << 18;
  schema::StoreOptions store;
  std::function<void(const RunProgress&)> on_progress;  ///< about every 1000 steps
  std::function<void(const std::string&)> on_notice;    ///< "resuming from step ..." etc.
  /// Polled at sample boundaries: true saves a checkpoint and returns (status interrupted);
  /// simulate, without a store, returns interrupted with the steps run and no summary.
  std::function<bool()> stop_requested;
  /// A run that completes compacts its store (schema/compact_store.hpp) when the store holds it
  /// alone and a twentieth of its pages are free (as after a migration): the same rows in less
  /// disk. Off only to compare the two files.
  bool compact_store = true;
};

enum class RunOutcome {
  completed,         ///< ran to the end in this call
  already_complete,  ///< the store held the complete run: nothing was run
  interrupted,       ///< stop_requested: a checkpoint was saved, call again to continue
};

struct RunResult {
  RunOutcome outcome = RunOutcome::completed;
  std::string run_id;
  engine::Summary summary;  ///< not set when interrupted
  std::uint64_t particles = 0;
  std::uint64_t steps = 0;              ///< the run's step count at return
  std::uint64_t resumed_from_step = 0;  ///< 0 for a fresh start
  std::uint64_t session_steps = 0;      ///< steps simulated by this call
  double session_seconds = 0;           ///< wall clock of this call
  double setup_seconds = 0;  ///< of session_seconds: before the first step (store, placement)
  double wall_seconds = 0;   ///< of all sessions (as stored)
  double cpu_seconds = 0;    ///< CPU time of all sessions (as stored)
  double particle_steps_per_second = 0;  ///< of this call (of the stored run when already complete)
  std::uint64_t neighbour_builds = 0;
  std::uint64_t collisions = 0;      ///< collision rows of the run in the store
  std::uint64_t samples = 0;         ///< sample rows of the run in the store
  std::uint64_t checkpoints = 0;     ///< checkpoints written by this call
  std::uint64_t measured_steps = 0;  ///< the window measured
  /// The warm-up the window started after: protocol.warmup_steps, or the one an auto warm-up
  /// took (physics.md §13).
  std::uint64_t warmup_steps = 0;
  /// Windows of an auto warm-up that drifted and became warm-up, in this call.
  std::uint64_t windows_restarted = 0;
  /// A targeted window: every target met (false: the cap was reached first); unset otherwise.
  std::optional<bool> target_met;
  /// The store compacted after the run completed (its sizes and the seconds it took), if it was.
  std::optional<schema::CompactedStore> compacted;
};

/// Runs `spec` into the store at `path` (created when missing) or resumes it there. A complete
/// run whose window is shorter than `spec` asks (or whose target it does not meet) grows from
/// its final state: the store then equals that of the longer run made in one go, save the
/// bookkeeping (sessions, wall clock, run_segments). Throws
/// engine::SceneError for an invalid spec (before touching the file), StoreError naming the file
/// for a file that is not a store, a store of a newer version, one that holds another run, or a
/// write that fails (full disk, permissions); engine::InstabilityError when the run becomes
/// unstable. After a failure the run is marked failed and what was committed stays intact.
RunResult execute_run(const schema::RunSpec& spec, const std::filesystem::path& path,
                      const ExecuteOptions& options = {});

/// The same run without a store (summary only). Recording collisions or samples needs a store:
/// asking for them throws engine::SceneError with key "record".
RunResult simulate(const schema::RunSpec& spec, const ExecuteOptions& options = {});

}  // namespace spinshear::runner
