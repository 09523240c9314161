#include "spinshear/schema/run_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "collision_insert.hpp"
#include "spinshear/schema/checksum.hpp"
#include "spinshear/schema/collision_sums.hpp"

namespace spinshear::schema {

using engine::Observable;

std::size_t RecordBuffer::bytes() const {
  return collisions_.size() * sizeof(engine::CollisionRecord) +
         samples_.size() * sizeof(engine::Sample);
}

void RecordBuffer::clear() {
  collisions_.clear();
  samples_.clear();
}

namespace {

std::int64_t as_int(std::uint64_t value, const Store& store, const char* what) {
  if (value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw StoreError(store.path(), std::string(what) + " " + std::to_string(value) +
                                       " does not fit SQLite's 64-bit signed INTEGER");
  return static_cast<std::int64_t>(value);
}

// The observables that are columns of sample_rows: since schema version 13 the view `samples`
// derives the engine's sums, halves and copies (0013_derived_columns.sql), so the table, not a
// list here, says which are stored.
std::vector<std::size_t> stored_observables(Store& store) {
  Statement s = store.prepare("SELECT name FROM pragma_table_info('sample_rows')");
  std::vector<std::string> columns;
  while (s.step()) columns.push_back(s.column_text(0));
  std::vector<std::size_t> stored;
  for (std::size_t k = 0; k < engine::kObservableCount; ++k)
    if (std::find(columns.begin(), columns.end(), engine::name(static_cast<Observable>(k))) !=
        columns.end())
      stored.push_back(k);
  return stored;
}

std::string sample_insert_sql(const std::vector<std::size_t>& observables) {
  std::string columns = "run, step, time, strain, max_overlap";
  std::string values = "?, ?, ?, ?, ?";
  for (const std::size_t k : observables) {
    columns += ", ";
    columns += engine::name(static_cast<Observable>(k));
    values += ", ?";
  }
  return "INSERT INTO sample_rows (" + columns + ") VALUES (" + values + ")";
}

constexpr const char* kUpdateRun =
    "UPDATE runs SET status = ?2, steps = ?3, wall_seconds = ?4, particle_steps_per_second = ?5, "
    "neighbour_builds = ?6, cpu_seconds = ?7 WHERE run = ?1";

// Binds the parameters of a statement in order: put(a)(b)(c).
struct Binder {
  Statement& statement;
  int index = 0;
  template <class T>
  Binder& operator()(const T& value) {
    statement.bind(++index, value);
    return *this;
  }
};

// A column's value in its type: an unsigned count as a checked INTEGER.
void bind_column(Binder& put, const std::string& column, const ColumnValue& value,
                 const Store& store) {
  if (const auto* real = std::get_if<double>(&value)) {
    put(*real);
  } else if (const auto* integer = std::get_if<std::int64_t>(&value)) {
    put(*integer);
  } else if (const auto* count = std::get_if<std::uint64_t>(&value)) {
    put(as_int(*count, store, column.c_str()));
  } else if (const auto* text = std::get_if<std::string>(&value)) {
    put(std::string_view(*text));
  } else {
    put.statement.bind_null(++put.index);
  }
}

}  // namespace

RunWriter::RunWriter(Store& store, const RunRow& row, const Session& session)
    : store_(store),
      particles_(row.particles),
      target_(row.target_error),
      max_measure_steps_(row.max_measure_steps),
      precision_(row.collision_precision) {
  const std::string& id = row.run_id;
  const std::string& canonical = row.canonical;
  {
    Transaction transaction(store_);
    const std::vector<StoredRun> runs = stored_runs(store_);
    if (runs.size() > 1)
      throw StoreError(store_.path(), "holds " + std::to_string(runs.size()) +
                                          " runs (a merged campaign database?): a run is written "
                                          "into a file of its own; use another file");
    // A store of identity version 1 holds the canonical text with the window (measure_steps)
    // and its hash: the same run over the same window.
    const bool same_legacy = runs.size() == 1 && runs[0].run_id == row.legacy_run_id &&
                             runs[0].canonical == row.legacy_canonical;
    if (runs.size() == 1 && !same_legacy && runs[0].canonical != canonical &&
        without_window(runs[0].canonical) == with_books(canonical))
      throw StoreError(store_.path(),
                       "holds this run (" + runs[0].run_id +
                           ") made by an older spinshear over another window (" +
                           identity_differences(runs[0].canonical, row.legacy_canonical) +
                           "); such a store keeps no final state, so the run cannot grow: "
                           "delete the file to redo it, or use another file");
    if (runs.size() == 1 && !same_legacy &&
        (runs[0].run_id != id || runs[0].canonical != canonical))
      throw StoreError(store_.path(), "holds another run (" + runs[0].run_id + ", " +
                                          std::string(to_string(runs[0].status)) +
                                          "), which differs from this one (" + id + ") in " +
                                          identity_differences(runs[0].canonical, canonical) +
                                          ": use another file, or delete this one to start over");
    if (runs.empty()) {
      // The run's columns come from the caller, the bookkeeping ones are listed here.
      std::string names =
          "run_id, canonical, N, status, code_version, host, started_at, sessions, steps, "
          "wall_seconds";
      std::string values = "?, ?, ?, ?, ?, ?, ?, 1, 0, 0";
      for (const auto& column : row.columns) {
        names += ", " + column.first;
        values += ", ?";
      }
      Statement insert = store_.prepare("INSERT INTO runs (" + names + ") VALUES (" + values + ")");
      Binder put{insert};
      put(std::string_view(id))(std::string_view(canonical));
      put(as_int(row.particles, store_, "N"));
      put(to_string(RunStatus::running));
      put(std::string_view(session.code_version));
      put(std::string_view(session.host));
      put(std::string_view(utc_now()));
      for (const auto& [name, value] : row.columns) bind_column(put, name, value, store_);
      insert.run();
      // Each disk's radius, so that SQL can join the collisions to the sizes.
      const std::int64_t key = sqlite3_last_insert_rowid(store_.handle());
      Statement disk =
          store_.prepare("INSERT INTO particles (run, particle, radius) VALUES (?1, ?2, ?3)");
      for (std::uint64_t i = 0; i < row.particles; ++i) {
        disk.bind(1, key)
            .bind(2, as_int(i, store_, "particle"))
            .bind(3, row.radii.empty() ? engine::kRadius : row.radii[i]);
        disk.run();
        disk.reset();
      }
    } else if (!runs[0].complete()) {
      Statement update = store_.prepare(
          "UPDATE runs SET sessions = sessions + 1, status = ?4, error = NULL, "
          "code_version = ?2, host = ?3 WHERE run = ?1");
      update.bind(1, runs[0].run)
          .bind(2, std::string_view(session.code_version))
          .bind(3, std::string_view(session.host))
          .bind(4, to_string(RunStatus::running));
      update.run();
    }
    if (runs.empty() || !runs[0].complete()) transaction.commit();
    stored_ = stored_runs(store_).front();
  }
  // A run stored before the precision existed keeps its rows where they are.
  {
    Statement s = store_.prepare("SELECT collision_precision FROM runs WHERE run = ?");
    s.bind(1, stored_.run);
    if (s.step())
      precision_ = parse_collision_precision(s.column_text(0)).value_or(CollisionPrecision::full);
  }
  if (stored_.complete()) return;
  prepare_statements();
}

void RunWriter::prepare_statements() {
  insert_collision_ = store_.prepare(collision_insert_sql(precision_, 1));
  insert_collisions_ = store_.prepare(collision_insert_sql(precision_, kCollisionsPerInsert));
  stored_observables_ = stored_observables(store_);
  insert_sample_ = store_.prepare(sample_insert_sql(stored_observables_));
  pair_base_ = as_int(particles_, store_, "N");
  update_run_ = store_.prepare(kUpdateRun);
}

// The run's collisions numbered after `last_id`: by their key range in collision_rows.
void RunWriter::delete_collisions_after(std::int64_t last_id) {
  if (precision_ == CollisionPrecision::single) {
    const CollisionIds keys = collision_keys(run(), {last_id + 1, kCollisionIdLimit - 1});
    Statement remove = store_.prepare("DELETE FROM collision_rows WHERE row_key BETWEEN ?1 AND ?2");
    remove.bind(1, keys.first).bind(2, keys.last);
    remove.run();
    return;
  }
  Statement remove =
      store_.prepare("DELETE FROM collision_rows_double WHERE run = ?1 AND collision_id > ?2");
  remove.bind(1, run()).bind(2, last_id);
  remove.run();
}

std::optional<StoredCheckpoint> RunWriter::checkpoint() {
  return read_checkpoint(store_, run());
}

bool StoredCheckpoint::intact() const {
  return !checksum || *checksum == crc32c(engine_state);
}

std::optional<StoredCheckpoint> read_checkpoint(Store& store, std::int64_t run) {
  // A store opened read-only is not migrated: one older than version 10 has no checksum column.
  const bool has_checksum = store.has_column("checkpoints", "engine_state_crc32c");
  Statement s = store.prepare(
      std::string("SELECT step, last_collision_id, samples, saved_at, engine_state, ") +
      (has_checksum ? "engine_state_crc32c" : "NULL") + " FROM checkpoints WHERE run = ?");
  s.bind(1, run);
  if (!s.step()) return std::nullopt;
  StoredCheckpoint c;
  c.step = static_cast<std::uint64_t>(s.column_int(0));
  c.last_collision_id = s.column_int(1);
  c.samples = static_cast<std::uint64_t>(s.column_int(2));
  c.saved_at = s.column_text(3);
  c.engine_state = s.column_blob(4);
  if (!s.is_null(5)) c.checksum = static_cast<std::uint32_t>(s.column_int(5));
  return c;
}

void RunWriter::discard_after(const std::optional<StoredCheckpoint>& checkpoint) {
  Transaction transaction(store_);
  delete_collisions_after(checkpoint ? checkpoint->last_collision_id : std::int64_t{0});
  Statement samples = store_.prepare("DELETE FROM sample_rows WHERE run = ?1 AND step > ?2");
  samples.bind(1, run()).bind(2, checkpoint ? as_int(checkpoint->step, store_, "step") : -1);
  samples.run();
  transaction.commit();
  last_collision_id_ = checkpoint ? checkpoint->last_collision_id : 0;
  samples_ = checkpoint ? checkpoint->samples : 0;
  checkpointed_collision_id_ = last_collision_id_;
  checkpointed_samples_ = samples_;
  batches_since_checkpoint_ = false;
  // Rows before the checkpoint were written by another session: their span is not known here.
  span_ = checkpointed_span_ =
      last_collision_id_ == 0 ? std::optional<CollisionRange>(CollisionRange{}) : std::nullopt;
  forget_written(last_collision_id_ == 0 && precision_ == CollisionPrecision::single);
}

void RunWriter::forget_written(bool keep) {
  written_.reset();
  if (keep) written_.emplace(run());
  checkpointed_written_ = 0;
}

// One collision's parameters base + 1 ... of an INSERT (collision_insert.hpp).
void RunWriter::bind_collision(Statement& s, int base, const engine::CollisionRecord& c) {
  const std::int64_t first_step = as_int(c.first_step, store_, "step");
  if (span_) {
    if (span_->collisions == 0) span_->first_step_min = span_->first_step_max = first_step;
    ++span_->collisions;
    span_->first_step_min = std::min(span_->first_step_min, first_step);
    span_->first_step_max = std::max(span_->first_step_max, first_step);
  }
  if (precision_ == CollisionPrecision::single) {
    // The key's low half, in engine order: (run - 1) << 32 | collision_id (collision_rows.hpp).
    if (last_collision_id_ + 1 >= kCollisionIdLimit || c.interference >= 65536)
      throw StoreError(store_.path(),
                       "collision " + std::to_string(last_collision_id_ + 1) +
                           " with n_int = " + std::to_string(c.interference) +
                           " is beyond what record.collision_precision = \"single\" stores "
                           "(2^32 collisions a run, n_int < 65536); use \"double\"");
    bind_collision_row(s, base, precision_, run(), pair_base_, c, first_step,
                       as_int(c.last_step - c.first_step + 1, store_, "contact_steps"),
                       ++last_collision_id_);
    if (written_) {
      if (written_->rows() < kWrittenLimit)
        written_->add(c, first_step);
      else
        forget_written(false);
    }
  } else {
    bind_collision_row(s, base, precision_, run(), pair_base_, c, first_step,
                       as_int(c.last_step, store_, "step"), 0);
  }
}

void RunWriter::append(const RecordBuffer& buffer) {
  // In engine order (collision_id follows it): full statements of 64 rows, then one by one.
  const std::vector<engine::CollisionRecord>& collisions = buffer.collisions();
  const int columns = collision_columns(precision_);
  std::size_t next = 0;
  for (; next + kCollisionsPerInsert <= collisions.size(); next += kCollisionsPerInsert) {
    for (std::size_t r = 0; r < kCollisionsPerInsert; ++r)
      bind_collision(insert_collisions_, static_cast<int>(r) * columns, collisions[next + r]);
    insert_collisions_.run();
  }
  for (; next < collisions.size(); ++next) {
    bind_collision(insert_collision_, 0, collisions[next]);
    insert_collision_.run();
  }
  if (!buffer.collisions().empty() && precision_ == CollisionPrecision::full)
    last_collision_id_ = sqlite3_last_insert_rowid(store_.handle());
  for (const engine::Sample& sample : buffer.samples()) {
    Statement& s = insert_sample_;
    s.bind(1, run()).bind(2, as_int(sample.step, store_, "step"));
    s.bind(3, sample.time).bind(4, sample.strain).bind(5, sample.max_overlap);
    int column = 5;
    for (const std::size_t k : stored_observables_) s.bind(++column, sample.values[k]);
    s.run();
  }
  samples_ += buffer.samples().size();
}

void RunWriter::write_records(const RecordBuffer& buffer) {
  if (buffer.empty()) return;
  try {
    if (!open_) open_.emplace(store_);
    append(buffer);
    // Each batch is committed on its own, on the writer thread while the engine steps. One
    // transaction from checkpoint to checkpoint, its pages flushed to the log batch by batch,
    // made SQLite rewrite every frame's checksum at the commit (read back, 10 MB at ν = 0.8)
    // while the engine waited after its last step. A rerun deletes what came after the
    // checkpoint it resumes from (discard_after), a failure here does (abandon).
    open_->commit();
    open_.reset();
    batches_since_checkpoint_ = true;
  } catch (const StoreError& e) {
    abandon();
    throw StoreError(store_.path(), "cannot write the records after the checkpoint at step " +
                                        std::to_string(stored_.steps) + ": " + e.reason());
  }
  pending_collisions_ += buffer.collisions().size();
  pending_samples_ += buffer.samples().size();
}

void RunWriter::abandon() noexcept {
  open_.reset();  // rolls back
  if (batches_since_checkpoint_) {
    // Best effort (a full disk may refuse even a delete): a rerun deletes them anyway.
    try {
      Transaction transaction(store_);
      delete_collisions_after(checkpointed_collision_id_);
      Statement samples = store_.prepare(
          "DELETE FROM sample_rows WHERE run = ?1 AND step > "
          "coalesce((SELECT step FROM checkpoints WHERE run = ?1), -1)");
      samples.bind(1, run());
      samples.run();
      transaction.commit();
      batches_since_checkpoint_ = false;
    } catch (const std::exception&) {
    }
  }
  last_collision_id_ = checkpointed_collision_id_;
  samples_ = checkpointed_samples_;
  span_ = checkpointed_span_;
  // The running sums cannot take rows back: a run that rolls back fails, and its rerun, which
  // resumes from a checkpoint, reads its rows back.
  if (written_ && written_->rows() != checkpointed_written_) forget_written(false);
  pending_collisions_ = pending_samples_ = 0;
}

void RunWriter::update_run(const Progress& progress, RunStatus status) {
  Statement& s = update_run_;
  s.bind(1, run()).bind(2, to_string(status));
  s.bind(3, as_int(progress.steps, store_, "step")).bind(4, progress.wall_seconds);
  const double rate = progress.wall_seconds > 0
                          ? static_cast<double>(progress.steps) * static_cast<double>(particles_) /
                                progress.wall_seconds
                          : std::numeric_limits<double>::quiet_NaN();
  s.bind(5, rate).bind(6, as_int(progress.neighbour_builds, store_, "neighbour_builds"));
  s.bind(7, progress.cpu_seconds);
  s.run();
}

void RunWriter::commit_checkpoint(RecordBuffer& buffer,
                                  const std::vector<std::uint8_t>& engine_state,
                                  const Progress& progress, RunStatus status) {
  try {
    if (!open_) open_.emplace(store_);
    append(buffer);
  } catch (const StoreError& e) {
    abandon();
    throw StoreError(store_.path(), "cannot save the checkpoint at step " +
                                        std::to_string(progress.steps) + ": " + e.reason());
  }
  pending_collisions_ += buffer.collisions().size();
  pending_samples_ += buffer.samples().size();
  commit_checkpoint(engine_state, progress, status);
  buffer.clear();
}

void RunWriter::commit_checkpoint(const std::vector<std::uint8_t>& engine_state,
                                  const Progress& progress, RunStatus status) {
  try {
    if (!open_) open_.emplace(store_);
    Statement s = store_.prepare(
        "INSERT OR REPLACE INTO checkpoints (run, step, saved_at, last_collision_id, samples, "
        "engine_state, engine_state_crc32c) VALUES (?, ?, ?, ?, ?, ?, ?)");
    s.bind(1, run()).bind(2, as_int(progress.steps, store_, "step"));
    s.bind(3, std::string_view(utc_now())).bind(4, last_collision_id_);
    s.bind(5, as_int(samples_, store_, "samples"))
        .bind(6, std::span<const std::uint8_t>(engine_state))
        .bind(7, static_cast<std::int64_t>(crc32c(engine_state)));
    s.run();
    update_run(progress, status);
    open_->commit();
    open_.reset();
  } catch (const StoreError& e) {
    abandon();
    throw StoreError(store_.path(), "cannot save the checkpoint at step " +
                                        std::to_string(progress.steps) + ": " + e.reason());
  }
  checkpointed_collision_id_ = last_collision_id_;
  checkpointed_samples_ = samples_;
  checkpointed_span_ = span_;
  checkpointed_written_ = written_ ? written_->rows() : 0;
  batches_since_checkpoint_ = false;
  stored_.steps = progress.steps;
  collisions_written_ += pending_collisions_;
  samples_written_ += pending_samples_;
  pending_collisions_ = pending_samples_ = 0;
  ++commits_;
}

void RunWriter::commit_window_restart(RecordBuffer& buffer,
                                      const std::vector<std::uint8_t>& engine_state,
                                      const Progress& progress, std::uint64_t warmup_steps) {
  try {
    // The records written since the last checkpoint go with the others.
    if (!open_) open_.emplace(store_);
    delete_collisions_after(0);
    Statement remove = store_.prepare("DELETE FROM sample_rows WHERE run = ?1");
    remove.bind(1, run());
    remove.run();
    Statement warmup = store_.prepare("UPDATE runs SET warmup_steps = ?2 WHERE run = ?1");
    warmup.bind(1, run()).bind(2, as_int(warmup_steps, store_, "warmup_steps"));
    warmup.run();
    Statement s = store_.prepare(
        "INSERT OR REPLACE INTO checkpoints (run, step, saved_at, last_collision_id, samples, "
        "engine_state, engine_state_crc32c) VALUES (?, ?, ?, 0, 0, ?, ?)");
    s.bind(1, run()).bind(2, as_int(progress.steps, store_, "step"));
    s.bind(3, std::string_view(utc_now())).bind(4, std::span<const std::uint8_t>(engine_state));
    s.bind(5, static_cast<std::int64_t>(crc32c(engine_state)));
    s.run();
    update_run(progress, RunStatus::running);
    open_->commit();
    open_.reset();
  } catch (const StoreError& e) {
    abandon();
    throw StoreError(store_.path(), "cannot restart the window at step " +
                                        std::to_string(progress.steps) + ": " + e.reason());
  }
  last_collision_id_ = checkpointed_collision_id_ = 0;
  span_ = checkpointed_span_ = CollisionRange{};
  forget_written(precision_ == CollisionPrecision::single);
  samples_ = checkpointed_samples_ = 0;
  batches_since_checkpoint_ = false;
  pending_collisions_ = pending_samples_ = 0;
  stored_.warmup_steps = warmup_steps;
  stored_.steps = progress.steps;
  ++commits_;
  buffer.clear();
}

void RunWriter::commit_completion(RecordBuffer& buffer, const engine::Measurement& measurement,
                                  const Progress& progress, std::uint64_t measured_steps,
                                  std::optional<bool> target_met) {
  const engine::Summary summary = measurement.summary();
  try {
    if (!open_) open_.emplace(store_);
    append(buffer);
    // The per-run aggregates of the collisions (collision_rows.hpp), from the rows as stored:
    // those this writer kept when they are all of the run's, else read back.
    const bool all_written = written_ && span_ && written_->rows() == span_->collisions;
    const CollisionRange range =
        write_collision_aggregates(store_, run(), span_, all_written ? &*written_ : nullptr);
    Statement insert = store_.prepare(
        "INSERT OR REPLACE INTO summaries (run, observable, unit, mean, stderr, samples, blocks, "
        "block_length, correlation_time, converged, drift, drift_stderr, drift_z, stationary) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    auto put = [&](std::string_view name, std::string_view unit, const engine::BlockEstimate& e) {
      insert.bind(1, run()).bind(2, name).bind(3, unit).bind(4, e.mean).bind(5, e.standard_error);
      insert.bind(6, as_int(e.samples, store_, "samples"))
          .bind(7, as_int(e.blocks, store_, "blocks"));
      insert.bind(8, as_int(e.block_length, store_, "block_length")).bind(9, e.correlation_time);
      insert.bind(10, std::int64_t{e.converged});
      // NaN (untested, undefined) is stored as NULL
      insert.bind(11, e.drift.difference).bind(12, e.drift.error).bind(13, e.drift.z);
      if (e.drift.stationary)
        insert.bind(14, std::int64_t{*e.drift.stationary});
      else
        insert.bind_null(14);
      insert.run();
    };
    for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
      const auto o = static_cast<Observable>(k);
      put(engine::name(o), engine::unit(o), summary[o]);
    }
    if (summary.gr_samples > 0) {
      put("g0", "1", summary.g0);
      put("g0_fit", "1", summary.g0_fit);
    }

    Statement results = store_.prepare(
        "INSERT OR REPLACE INTO run_results (run, samples, gr_samples, max_overlap, "
        "profile_deviation, collisions, g0_window, g0_peak_width) VALUES (?, ?, ?, ?, ?, ?, ?, "
        "?)");
    results.bind(1, run()).bind(2, as_int(summary.samples, store_, "samples"));
    results.bind(6, as_int(range.collisions, store_, "collisions"));
    results.bind(3, as_int(summary.gr_samples, store_, "gr_samples"));
    // The column is NOT NULL (0001): an undefined deviation (γ̇ = 0) is stored as 0, and read
    // back as NaN from the run's gamma_dot (load_summary).
    results.bind(4, summary.max_overlap)
        .bind(5, std::isnan(summary.profile_deviation) ? 0.0 : summary.profile_deviation);
    const bool has_gr = summary.gr_samples > 0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    results.bind(7, has_gr ? summary.g0_window.window : nan);
    // NULL: no g(r), or no peak within the ladder (+inf)
    results.bind(8, has_gr && std::isfinite(summary.g0_window.peak_width)
                        ? summary.g0_window.peak_width
                        : nan);
    results.run();

    Statement ladder = store_.prepare(
        "INSERT OR REPLACE INTO contact_distribution (run, rung, bin, r_lower, r_upper, count) "
        "VALUES (?, ?, ?, ?, ?, ?)");
    if (summary.gr_samples > 0)
      for (std::size_t k = 0; k < engine::ContactLadder::kRungs; ++k) {
        const double width = engine::ContactLadder::window(k) / engine::ContactLadder::kRungBins;
        for (std::size_t b = 0; b < engine::ContactLadder::kRungBins; ++b) {
          const double lower = 2.0 * engine::kRadius + static_cast<double>(b) * width;
          ladder.bind(1, run()).bind(2, static_cast<std::int64_t>(k));
          ladder.bind(3, static_cast<std::int64_t>(b)).bind(4, lower).bind(5, lower + width);
          ladder.bind(
              6, as_int(measurement.contact().counts()[k * engine::ContactLadder::kRungBins + b],
                        store_, "count"));
          ladder.run();
        }
      }

    Statement gr = store_.prepare(
        "INSERT OR REPLACE INTO pair_distribution (run, bin, r, count, g) VALUES (?, ?, ?, ?, ?)");
    for (std::size_t b = 0; b < summary.gr_g.size(); ++b) {
      gr.bind(1, run()).bind(2, static_cast<std::int64_t>(b)).bind(3, summary.gr_r[b]);
      gr.bind(4, as_int(measurement.gr_counts()[b], store_, "count")).bind(5, summary.gr_g[b]);
      gr.run();
    }
    Statement profile = store_.prepare(
        "INSERT OR REPLACE INTO profiles (run, bin, y, velocity_x, affine_velocity_x, omega, nu) "
        "VALUES (?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t b = 0; b < summary.profile.size(); ++b) {
      const engine::ProfileBin& bin = summary.profile[b];
      profile.bind(1, run()).bind(2, static_cast<std::int64_t>(b)).bind(3, bin.y_centre);
      profile.bind(4, bin.velocity_x).bind(5, bin.affine_velocity_x).bind(6, bin.omega);
      profile.bind(7, bin.nu);
      profile.run();
    }
    // The checkpoint committed at the end of the window is the final state the run grows from.
    Statement keep = store_.prepare("UPDATE checkpoints SET final = 1 WHERE run = ?");
    keep.bind(1, run());
    keep.run();
    update_run(progress, RunStatus::complete);
    const std::string now = utc_now();
    Statement finished = store_.prepare(
        "UPDATE runs SET finished_at = ?2, error = NULL, measure_steps = ?3, target_met = ?4 "
        "WHERE run = ?1");
    finished.bind(1, run()).bind(2, std::string_view(now));
    finished.bind(3, as_int(measured_steps, store_, "measure_steps"));
    if (target_met)
      finished.bind(4, std::int64_t{*target_met});
    else
      finished.bind_null(4);
    finished.run();
    Statement segment = store_.prepare(
        "INSERT INTO run_segments (run, segment, first_step, last_step, measure_steps, "
        "target_error, target_met, code_version, finished_at) SELECT ?1, "
        "coalesce((SELECT max(segment) FROM run_segments WHERE run = ?1), 0) + 1, "
        "coalesce((SELECT max(last_step) FROM run_segments WHERE run = ?1), 0), ?2, ?3, "
        "r.target_error, ?4, r.code_version, ?5 FROM runs AS r WHERE r.run = ?1");
    segment.bind(1, run()).bind(2, as_int(progress.steps, store_, "step"));
    segment.bind(3, as_int(measured_steps, store_, "measure_steps"));
    if (target_met)
      segment.bind(4, std::int64_t{*target_met});
    else
      segment.bind_null(4);
    segment.bind(5, std::string_view(now));
    segment.run();
    open_->commit();
    open_.reset();
  } catch (const StoreError& e) {
    abandon();
    throw StoreError(store_.path(), "cannot save the results of the finished run: " + e.reason());
  }
  checkpointed_collision_id_ = last_collision_id_;
  checkpointed_samples_ = samples_;
  checkpointed_span_ = span_;
  batches_since_checkpoint_ = false;
  forget_written(false);  // summed: a run that grows reads its rows back
  collisions_written_ += pending_collisions_ + buffer.collisions().size();
  samples_written_ += pending_samples_ + buffer.samples().size();
  pending_collisions_ = pending_samples_ = 0;
  ++commits_;
  buffer.clear();
  stored_.status = RunStatus::complete;
}

void RunWriter::reopen_to_grow() {
  Transaction transaction(store_);
  if (store_.count("SELECT 1 FROM checkpoints WHERE run = " + std::to_string(run()) +
                   " AND final = 1") == 0)
    throw StoreError(store_.path(),
                     "holds the complete run " + stored_.run_id +
                         " without its final state (made by an older spinshear, or its state "
                         "was removed), so it cannot grow: delete the file to redo it");
  const std::string key = std::to_string(run());
  for (const char* table : {"summaries", "run_results", "pair_distribution", "profiles",
                            "collision_ranges", "roughness_by_angle", "roughness_by_run"})
    store_.execute(std::string("DELETE FROM ") + table + " WHERE run = " + key);
  for (const char* table : kCollisionSumTables)
    store_.execute(std::string("DELETE FROM ") + table + " WHERE run = " + key);
  store_.execute("DELETE FROM snapshots WHERE final = 1 AND run = " + key);
  store_.execute("UPDATE checkpoints SET final = 0 WHERE run = " + key);
  const Session session = this_session();
  Statement update = store_.prepare(
      "UPDATE runs SET sessions = sessions + 1, status = ?4, error = NULL, finished_at = NULL, "
      "code_version = ?2, host = ?3, target_error = ?5, max_measure_steps = ?6, "
      "target_met = NULL WHERE run = ?1");
  update.bind(1, run())
      .bind(2, std::string_view(session.code_version))
      .bind(3, std::string_view(session.host))
      .bind(4, to_string(RunStatus::running));
  if (target_.empty())
    update.bind_null(5).bind_null(6);
  else
    update.bind(5, std::string_view(target_)).bind(6, as_int(max_measure_steps_, store_, "cap"));
  update.run();
  transaction.commit();
  stored_ = stored_runs(store_).front();
  prepare_statements();
}

void RunWriter::mark_failed(const std::string& error) noexcept {
  try {
    // Never downgrade a run another session completed (issue: two simulate on one store).
    Statement s =
        store_.prepare("UPDATE runs SET status = ?3, error = ?2 WHERE run = ?1 AND status <> ?4");
    s.bind(1, run()).bind(2, std::string_view(error)).bind(3, to_string(RunStatus::failed));
    s.bind(4, to_string(RunStatus::complete));
    s.run();
  } catch (...) {
    // The store cannot take even this (full disk): the error itself still reaches the user.
  }
}

}  // namespace spinshear::schema
