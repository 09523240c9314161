#pragma once
// One run in a store: its row in `runs`, its records, checkpoints and summary. The writer
// commits the records that arrived since the last commit together with the checkpoint that
// follows them, in one transaction, so a killed run resumes from its last checkpoint and loses
// or duplicates nothing (architecture.md, principles).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "spinshear/engine/collision.hpp"
#include "spinshear/engine/measurement.hpp"
#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

/// The records of a run between two commits; the engine's collision sink.
class RecordBuffer final : public engine::CollisionSink {
 public:
  void on_collision(const engine::CollisionRecord& record) override {
    collisions_.push_back(record);
  }
  void add(const engine::Sample& sample) { samples_.push_back(sample); }
  const std::vector<engine::CollisionRecord>& collisions() const { return collisions_; }
  const std::vector<engine::Sample>& samples() const { return samples_; }
  std::size_t records() const { return collisions_.size() + samples_.size(); }
  bool empty() const { return records() == 0; }
  std::size_t bytes() const;
  void clear();
  void swap(RecordBuffer& other) noexcept {
    collisions_.swap(other.collisions_);
    samples_.swap(other.samples_);
  }

 private:
  std::vector<engine::CollisionRecord> collisions_;
  std::vector<engine::Sample> samples_;
};

/// Who writes: stored in runs.code_version and runs.host for the latest session.
struct Session {
  std::string code_version;  ///< default: this build's version (project version + git commit)
  std::string host;          ///< default: gethostname()
};
Session this_session();
/// Now as ISO 8601 UTC, e.g. "2026-12-14T03:40:57Z".
std::string utc_now();

/// The status of a run in its store; the store holds it as text, to_string's.
enum class RunStatus { running, interrupted, failed, complete };
/// "running", "interrupted", "failed", "complete": the text of runs.status.
std::string_view to_string(RunStatus status);
/// The status of run `run_id`'s runs.status text as read from `file`: the one place a stored
/// text becomes a RunStatus. Any other text is a StoreError naming the file, the run and the
/// allowed texts.
RunStatus parse_run_status(std::string_view text, const std::filesystem::path& file,
                           std::string_view run_id);
/// How many runs of the store have this status.
std::int64_t count_runs(Store& store, RunStatus status);

/// A value of a column of `runs`: NULL, a real, an integer (an unsigned count is checked to fit
/// SQLite's signed 64-bit INTEGER) or text.
using ColumnValue = std::variant<std::monostate, double, std::int64_t, std::uint64_t, std::string>;

/// A run as the store registers it: its identity and its row of `runs`, made by the caller from
/// the run's specification and the parameter registry (runner/run_row.hpp), so the store knows
/// no parameter by name beyond its own bookkeeping.
struct RunRow {
  std::string run_id, canonical;
  /// The same run in identity version 1 (docs/schema.md): a store made then holds these.
  std::string legacy_run_id, legacy_canonical;
  std::uint64_t particles = 0;  ///< N
  /// Each disk's radius by id [a] (the table `particles`); empty: every radius is a.
  std::vector<double> radii;
  /// The columns beyond the bookkeeping ones, by name (the registry's, the realised nu, ...).
  std::vector<std::pair<std::string, ColumnValue>> columns;
  /// A targeted window's target (runs.target_error) and cap; "" and 0 for a fixed window.
  std::string target_error;
  std::uint64_t max_measure_steps = 0;
  /// The table its collisions go to (collision_rows.hpp); runs.collision_precision says it.
  CollisionPrecision collision_precision = CollisionPrecision::single;
};

/// A canonical text without its line measure_steps=N: identity version 1 as version 2 (the
/// text of version 2 unchanged).
std::string without_window(const std::string& canonical);
/// A canonical text as the same run with its collisions' energy books has it: without the line
/// collision_books=0. A store of identity version 1, which predates the choice, had the books,
/// so it is the same run as a text of version 2 when without_window(v1) == with_books(v2).
std::string with_books(const std::string& canonical);
/// "mu (stored 0.3, now 0.5), box (...)": the keys in which two canonical texts differ (at most
/// six), numbers as a user would type them; "its identity hash" when none does.
std::string identity_differences(const std::string& stored, const std::string& now);

/// A run's row of the `runs` table (the bookkeeping part).
struct StoredRun {
  std::int64_t run = 0;  ///< the row's key inside this file
  std::string run_id, canonical, error, code_version, host, started_at, finished_at;
  RunStatus status = RunStatus::running;
  std::uint64_t particles = 0, steps = 0, sessions = 0, neighbour_builds = 0;
  double wall_seconds = 0, particle_steps_per_second = 0;
  double cpu_seconds = 0;  ///< CPU time of all sessions (0 for runs stored before it was kept)
  /// runs.warmup_steps: where the window starts; an auto warm-up's grows as windows fail.
  std::uint64_t warmup_steps = 0;
  bool complete() const { return status == RunStatus::complete; }
};
std::vector<StoredRun> stored_runs(Store& store);

struct StoredCheckpoint {
  std::uint64_t step = 0;
  std::int64_t last_collision_id = 0;
  std::uint64_t samples = 0;
  std::string saved_at;
  std::vector<std::uint8_t> engine_state;
  /// The CRC-32C of engine_state written with it (checksum.hpp); nullopt for a checkpoint of a
  /// store older than schema version 10.
  std::optional<std::uint32_t> checksum;
  /// Whether engine_state has the checksum written with it (true when there is none).
  bool intact() const;
};

/// The latest checkpoint of the run with key `run`, read without writing (nullopt: none).
std::optional<StoredCheckpoint> read_checkpoint(Store& store, std::int64_t run);

/// What each commit records about the work done so far.
struct Progress {
  std::uint64_t steps = 0;  ///< the simulation's step count
  double wall_seconds = 0;  ///< of all sessions, up to this commit
  std::uint64_t neighbour_builds = 0;
  double cpu_seconds = 0;  ///< CPU time (user + system) of all sessions, up to this commit
};

class RunWriter {
 public:
  /// Opens `row`'s run in `store`: registers it (status running) when the file holds no run,
  /// or takes it up for another session. Throws StoreError naming the file when it holds
  /// another run (listing the parameters that differ) or more than one run. A complete run is
  /// not touched: stored().complete() tells, and nothing may be written then.
  RunWriter(Store& store, const RunRow& row, const Session& session = this_session());

  const StoredRun& stored() const { return stored_; }
  std::int64_t run() const { return stored_.run; }
  Store& store() { return store_; }

  /// The latest checkpoint, if any.
  std::optional<StoredCheckpoint> checkpoint();
  /// Deletes records written after `checkpoint` (all of them when there is none), so that
  /// resuming from it re-creates them exactly once.
  void discard_after(const std::optional<StoredCheckpoint>& checkpoint);

  /// Writes the buffer and the checkpoint `engine_state` taken at `progress.steps` in one
  /// transaction, then clears the buffer. `status` is running or interrupted.
  void commit_checkpoint(RecordBuffer& buffer, const std::vector<std::uint8_t>& engine_state,
                         const Progress& progress, RunStatus status = RunStatus::running);
  /// The same in pieces, for a writer that takes records as they come (RecordQueue): each
  /// buffer is committed at once, and abandon() deletes what came after the last checkpoint
  /// after a failure, so that the store stays at that checkpoint (a rerun deletes it too, when
  /// a kill left it: discard_after).
  void write_records(const RecordBuffer& buffer);
  void commit_checkpoint(const std::vector<std::uint8_t>& engine_state, const Progress& progress,
                         RunStatus status = RunStatus::running);
  void abandon() noexcept;
  /// An auto warm-up's window drifted (physics.md §13): in one transaction its records are
  /// deleted (those in `buffer` too), runs.warmup_steps becomes `warmup_steps`, where the next
  /// window starts, and the checkpoint `engine_state` taken there (with a fresh measurement) is
  /// saved.
  void commit_window_restart(RecordBuffer& buffer, const std::vector<std::uint8_t>& engine_state,
                             const Progress& progress, std::uint64_t warmup_steps);
  /// Writes the last records, the summary, g(r) and profiles, marks the run complete, records
  /// its segment and keeps its latest checkpoint as the final state (the caller commits that
  /// checkpoint at the end of the window, before the open collisions are closed), in one
  /// transaction. `measured_steps`: the window measured; `target_met`: for a targeted window.
  void commit_completion(RecordBuffer& buffer, const engine::Measurement& measurement,
                         const Progress& progress, std::uint64_t measured_steps,
                         std::optional<bool> target_met);
  /// Takes a complete run up again to grow it (a longer window or a tighter target): its final
  /// state becomes the checkpoint to resume from, its results and final frame are removed
  /// (completion writes them anew), its records stay. Throws StoreError when it has no final
  /// state (a store of a spinshear before 0.5, or one whose state was removed).
  void reopen_to_grow();
  /// Marks the run failed with `error` (best effort: a full disk may prevent even that).
  void mark_failed(const std::string& error) noexcept;

  std::uint64_t collisions_written() const { return collisions_written_; }
  std::uint64_t samples_written() const { return samples_written_; }
  std::uint64_t commits() const { return commits_; }

 private:
  void append(const RecordBuffer& buffer);
  void bind_collision(Statement& s, int base, const engine::CollisionRecord& c);
  void update_run(const Progress& progress, RunStatus status);
  void prepare_statements();
  void delete_collisions_after(std::int64_t last_id);

  Store& store_;
  StoredRun stored_;
  std::uint64_t particles_ = 0;
  std::string target_;  ///< the row's target_error ("" for a fixed window)
  std::uint64_t max_measure_steps_ = 0;
  CollisionPrecision precision_ = CollisionPrecision::single;
  Statement insert_collision_, insert_collisions_, insert_sample_, update_run_;
  std::int64_t pair_base_ = 0;  ///< N, which numbers a collision's pair of disks
  /// The observables sample_rows keeps, by index: the view `samples` derives the others.
  std::vector<std::size_t> stored_observables_;
  std::optional<Transaction> open_;  ///< records written since the last commit
  std::int64_t last_collision_id_ = 0;
  std::uint64_t samples_ = 0;
  std::int64_t checkpointed_collision_id_ = 0;  ///< last_collision_id_ at the last checkpoint
  bool batches_since_checkpoint_ = false;       ///< write_records committed after it
  std::uint64_t checkpointed_samples_ = 0;
  /// The count and first_step span of the run's rows while this writer wrote them all (from an
  /// empty table): its completion then needs no read of them. nullopt when rows came before.
  std::optional<CollisionRange> span_, checkpointed_span_;
  /// The aggregates of the rows written, summed as they are bound (single precision, while every
  /// row of the run is this writer's and there are at most kWrittenLimit): the completion then
  /// neither reads the table back nor sums it after the last step. `checkpointed_written_` rows of
  /// them were written by the last checkpoint.
  std::optional<RunningCollisionAggregates> written_;
  std::size_t checkpointed_written_ = 0;
  /// 2^20 rows, 48 MiB at most (24 B a row kept, and the β values of the sums; the memory
  /// estimate's schema::kWrittenCollisionBytes): a larger run's completion reads its rows back
  /// (0.5 s per million).
  static constexpr std::size_t kWrittenLimit = std::size_t{1} << 20;
  void forget_written(bool keep);
  std::uint64_t pending_collisions_ = 0, pending_samples_ = 0;  ///< written since the checkpoint
  std::uint64_t collisions_written_ = 0, samples_written_ = 0, commits_ = 0;
};

/// The window a complete run holds (runner/run_row.hpp judges it against a spec).
struct StoredWindow {
  std::uint64_t measured_steps = 0;  ///< runs.measure_steps
  bool can_grow = false;             ///< the store keeps the final state a run grows from
};
/// Throws StoreError naming the file when it has no run `run`.
StoredWindow stored_window(Store& store, std::int64_t run);

/// The summary of a complete run as stored: observables, g0, profiles and g(r).
engine::Summary load_summary(Store& store, std::int64_t run);

}  // namespace spinshear::schema
