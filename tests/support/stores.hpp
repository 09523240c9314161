#pragma once
// Stores for the tests: small real runs (the specs, executed into run stores and merged into a
// campaign database), synthetic runs written by plain SQL, and exact dumps of tables (doubles as
// hexadecimal floating point, so equal text is equal bits), read with a plain SQLite connection.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "spinshear/engine/protocol.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/runner/run_row.hpp"
#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/run_spec.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {
// Running a run is the runner's job; the store's tests run some to have stores to test.
using runner::execute_run;
using runner::ExecuteOptions;
using runner::run_row;
using runner::RunOutcome;
using runner::RunProgress;
using runner::RunResult;
using runner::simulate;
}  // namespace spinshear::schema

namespace spinshear::test_support {

namespace fs = std::filesystem;

/// A small sheared run (L = 20, Δt = 0.01, warm-up strain 0.5, a sample every 20 steps, g(r)
/// every 5 samples) of the scene (ν, μ, γ̇) with `seed`, measured over `measure_strain`.
inline schema::RunSpec small_run(double nu, double mu, double gamma_dot, std::uint64_t seed,
                                 double measure_strain) {
  schema::RunSpec spec;
  spec.scene.nu = nu;
  spec.scene.mu = mu;
  spec.scene.gamma_dot = gamma_dot;
  spec.scene.box = 20.0;
  spec.scene.dt = 0.01;
  spec.scene.seed = seed;
  spec.protocol.warmup_steps = engine::steps_for(0.5, -1.0, spec.scene, "warmup");
  spec.protocol.measure_steps = engine::steps_for(measure_strain, -1.0, spec.scene, "measure");
  spec.protocol.sample_interval = 20;
  spec.protocol.gr_interval = 5;
  return spec;
}

/// A small, fast, sheared frictional scene (N = 89) that collides a lot, recording everything
/// (the collisions' energy books too).
inline schema::RunSpec small_spec(double measure_strain = 1.0) {
  schema::RunSpec spec = small_run(0.7, 0.3, 1e-2, 11, measure_strain);
  spec.record = {true, true, true};
  spec.record.collision_books = true;
  return spec;
}

/// A tiny sheared frictional run with the torque given as τ̃/γ̇², recording collisions and g(r).
inline schema::RunSpec tiny_spec(double nu, double mu, double gamma_dot, double tau_scaled,
                                 double measure_strain = 1.5) {
  schema::RunSpec spec = small_run(nu, mu, gamma_dot, 7, measure_strain);
  spec.scene.tau = tau_scaled * gamma_dot * gamma_dot;
  spec.torque_form = schema::TorqueForm::tau_scaled;
  spec.record = {true, false, true};
  return spec;
}

/// `spec` run into `file` and stopped at its `polls`-th poll for a stop: an interrupted run, its
/// checkpoint there to resume from.
inline runner::RunResult execute_until_poll(const schema::RunSpec& spec, const fs::path& file,
                                            int polls) {
  runner::ExecuteOptions options;
  int polled = 0;
  options.stop_requested = [&polled, polls] { return ++polled == polls; };
  return runner::execute_run(spec, file, options);
}

/// One value exactly: doubles as hexadecimal floating point, so equal text is equal bits.
inline std::string exact_text(sqlite3_stmt* s, int column) {
  switch (sqlite3_column_type(s, column)) {
    case SQLITE_NULL:
      return "NULL";
    case SQLITE_INTEGER:
      return std::to_string(sqlite3_column_int64(s, column));
    case SQLITE_FLOAT:
      return fmt::format("{:a}", sqlite3_column_double(s, column));
    case SQLITE_BLOB:
      return "blob:" + std::to_string(sqlite3_column_bytes(s, column));
    default:
      return std::string(reinterpret_cast<const char*>(sqlite3_column_text(s, column)));
  }
}

/// Every row of `sql`, each as its values joined by '|', read with a plain SQLite connection
/// (read-only, so the check itself changes nothing).
inline std::vector<std::string> dump(const fs::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::string message = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error("cannot open " + file.string() + ": " + message);
  }
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
    std::string message = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error("cannot prepare " + sql + ": " + message);
  }
  std::vector<std::string> rows;
  int rc;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    std::string row;
    for (int c = 0; c < sqlite3_column_count(s); ++c) {
      if (c > 0) row += '|';
      row += exact_text(s, c);
    }
    rows.push_back(row);
  }
  const std::string message = sqlite3_errmsg(db);
  sqlite3_finalize(s);
  sqlite3_close(db);
  if (rc != SQLITE_DONE) throw std::runtime_error("cannot run " + sql + ": " + message);
  return rows;
}

inline std::string scalar(const fs::path& file, const std::string& sql) {
  const auto rows = dump(file, sql);
  return rows.empty() ? "" : rows.front();
}

/// The results of a run that must not depend on how often it was interrupted.
inline std::vector<std::string> results_of(const fs::path& file) {
  std::vector<std::string> all;
  for (const char* sql :
       {"SELECT run_id, canonical, N, nu, status, steps, neighbour_builds, warmup_steps FROM runs",
        "SELECT * FROM summaries ORDER BY run, observable",
        "SELECT * FROM run_results ORDER BY run", "SELECT * FROM samples ORDER BY run, step",
        "SELECT * FROM collisions ORDER BY collision_id",
        "SELECT * FROM pair_distribution ORDER BY run, bin",
        "SELECT * FROM profiles ORDER BY run, bin",
        "SELECT * FROM contact_distribution ORDER BY run, rung, bin",
        "SELECT count(*) FROM checkpoints"}) {
    all.push_back(std::string("-- ") + sql);
    for (auto& row : dump(file, sql)) all.push_back(std::move(row));
  }
  return all;
}

/// The columns of a store that hold the clock (when and how fast a session ran): two runs of
/// the same science differ only in these.
inline const std::vector<std::string> kClockColumns = {
    "started_at", "finished_at", "wall_seconds", "cpu_seconds", "particle_steps_per_second",
    "saved_at"};

/// Every row of every table of the file, each table's columns in order but those in `skip`,
/// its rows sorted by them; numbers exact (hexadecimal floating point) and blobs as hex bytes,
/// so equal text is equal bits.
inline std::vector<std::string> every_row(const fs::path& file,
                                          const std::vector<std::string>& skip) {
  std::vector<std::string> all;
  for (const std::string& table :
       dump(file,
            "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE "
            "'sqlite_%' ORDER BY name")) {
    std::string columns;
    for (const std::string& column :
         dump(file, "SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid")) {
      if (std::find(skip.begin(), skip.end(), column) != skip.end()) continue;
      // A blob's bytes as text (hex() of any other value is of its text, so only blobs).
      columns += (columns.empty() ? "" : ", ") +
                 fmt::format(
                     "CASE typeof(\"{0}\") WHEN 'blob' THEN 'x' || hex(\"{0}\") ELSE "
                     "\"{0}\" END",
                     column);
    }
    all.push_back("-- " + table);
    std::vector<std::string> rows = dump(file, "SELECT " + columns + " FROM \"" + table + "\"");
    std::sort(rows.begin(), rows.end());
    for (auto& row : rows) all.push_back(std::move(row));
  }
  return all;
}

/// Runs a statement on the file with a plain SQLite connection (to set up odd files).
inline void raw_execute(const fs::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open(file.c_str(), &db);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  if (rc != SQLITE_OK) throw std::runtime_error("raw_execute " + sql + ": " + message);
}

/// SQL that undoes version 13's samples: every column stored again, in a table `samples`.
inline constexpr const char* kStoreEverySampleColumn =
    "CREATE TABLE samples_v12 AS SELECT * FROM samples; DROP VIEW samples; DROP TABLE "
    "sample_rows; ALTER TABLE samples_v12 RENAME TO samples; ";

/// Rewrites the default-precision collisions of `store` in the layout of schema versions 9 to 11
/// (a WITHOUT ROWID table of float32 bits, one value a column), with version 9's views, and its
/// samples as the table of versions 1 to 12 (every column stored), and without version 14's
/// runs.collision_books, so that a test makes an older
/// store from a new one. The values are the packed rows' own; the angles' float32 roundings lie
/// within 0.32 of a unit of their 24-bit grid, so that 0012 packs them back to the same integers.
inline void write_version_11_layout(schema::Store& store) {
  struct Row {
    std::int64_t run;
    schema::StoredCollision c;
  };
  std::vector<Row> rows;
  {
    schema::Statement runs =
        store.prepare("SELECT run FROM runs WHERE collision_precision = 'single' ORDER BY run");
    while (runs.step()) {
      const std::int64_t run = runs.column_int(0);
      schema::CollisionCursor cursor(store, run);
      schema::StoredCollision c;
      while (cursor.next(c)) rows.push_back({run, c});
    }
  }
  store.execute(
      "DROP TRIGGER collision_rows_of_a_deleted_run; DROP VIEW collisions_derived; DROP VIEW "
      "collisions; DROP TABLE collision_rows; "
      // version 14 undone (after the views of version 15, which read it): runs.collision_books
      "ALTER TABLE runs DROP COLUMN collision_books; "
      "CREATE TABLE collision_rows (run INTEGER NOT NULL REFERENCES runs (run) ON DELETE CASCADE, "
      "collision_id INTEGER NOT NULL, i INTEGER NOT NULL, j INTEGER NOT NULL, first_step INTEGER "
      "NOT NULL, contact_steps INTEGER NOT NULL, pre_phi INTEGER NOT NULL, pre_xi_n INTEGER NOT "
      "NULL, pre_xi_t INTEGER NOT NULL, post_phi INTEGER, post_xi_n INTEGER, post_xi_t INTEGER, "
      "max_overlap INTEGER NOT NULL, interference INTEGER NOT NULL, complete INTEGER NOT NULL "
      "CHECK (complete IN (0, 1)), friction_work INTEGER, normal_work INTEGER, spring_energy "
      "INTEGER, PRIMARY KEY (run, collision_id)) WITHOUT ROWID");
  schema::Statement insert = store.prepare(
      "INSERT INTO collision_rows VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  auto bits = [&](int index, double value) {
    if (const auto b = schema::float32_bits(value))
      insert.bind(index, std::int64_t{*b});
    else
      insert.bind_null(index);
  };
  for (const auto& [run, c] : rows) {
    insert.bind(1, run).bind(2, c.collision_id).bind(3, c.i).bind(4, c.j);
    insert.bind(5, c.first_step).bind(6, c.last_step - c.first_step + 1);
    bits(7, std::atan2(c.pre.ky, c.pre.kx));
    bits(8, c.pre.xi_n);
    bits(9, c.pre.xi_t);
    bits(10, c.complete ? std::atan2(c.post.ky, c.post.kx) : std::nan(""));
    bits(11, c.post.xi_n);
    bits(12, c.post.xi_t);
    bits(13, c.max_overlap);
    insert.bind(14, c.interference).bind(15, std::int64_t{c.complete});
    bits(16, c.friction_work);
    bits(17, c.normal_work);
    bits(18, c.spring_energy);
    insert.run();
  }
  // Version 9's views, from its migration.
  const std::string views(schema::migrations().at(8).sql);
  store.execute(views.substr(views.find("CREATE VIEW collisions AS")));
  // Version 13 undone: the samples' derived columns stored again.
  store.execute(kStoreEverySampleColumn);
}

/// Every row of `table` with its run's run_id in place of the file's own keys, each value
/// exact, sorted; `skip` names columns left out.
inline std::vector<std::string> table_rows(const fs::path& database, const std::string& table,
                                           const std::vector<std::string>& skip = {}) {
  std::string select = "SELECT r.run_id";
  for (const std::string& row :
       dump(database, "SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid")) {
    if (row == "run" || row == "collision_id") continue;
    if (std::find(skip.begin(), skip.end(), row) != skip.end()) continue;
    select += ", t.\"" + row + "\"";
  }
  select += " FROM " + table + " AS t JOIN runs AS r ON r.run = t.run";
  std::vector<std::string> rows = dump(database, select);
  std::sort(rows.begin(), rows.end());
  return rows;
}

/// The one row of a run store's `runs` table: status, steps, sessions.
struct StoreRow {
  bool exists = false;
  std::string status, error;
  std::int64_t steps = 0, sessions = 0;
};

inline StoreRow store_row(const fs::path& store) {
  StoreRow r;
  if (!fs::exists(store)) return r;
  try {
    schema::Store s(store, {.read_only = true, .create = false});
    schema::Statement q =
        s.prepare("SELECT status, coalesce(error, ''), steps, sessions FROM runs");
    if (q.step()) {
      r.exists = true;
      r.status = q.column_text(0);
      r.error = q.column_text(1);
      r.steps = q.column_int(2);
      r.sessions = q.column_int(3);
    }
  } catch (const std::exception&) {
  }
  return r;
}

/// Executes every spec into its own run store under `folder` and merges them all into
/// `campaign` (created); returns the run files.
inline std::vector<fs::path> build_campaign(const std::vector<schema::RunSpec>& specs,
                                            const fs::path& folder, const fs::path& campaign) {
  std::vector<fs::path> files;
  runner::ExecuteOptions options;
  options.checkpoint_seconds = 0;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const fs::path file = folder / ("run-" + std::to_string(k) + ".sqlite");
    runner::execute_run(specs[k], file, options);
    files.push_back(file);
  }
  schema::Store store(campaign);
  for (const auto& file : files) schema::merge_store(store, file);
  return files;
}

/// A store with the schema and one `runs` row, written by plain SQL; returns the run key.
inline std::int64_t insert_synthetic_run(schema::Store& store, const std::string& run_id, double nu,
                                         double mu, double gamma_dot, double tau) {
  store.execute(
      "INSERT INTO runs (run_id, canonical, N, nu, nu_requested, mu, gamma_dot, tau, tau_scaled, "
      "torque_given_as, box, dt, seed, replica, friction_rule, velocity_noise, warmup_steps, "
      "measure_steps, sample_interval, gr_interval, overlap_limit, gr_range, gr_bin_width, "
      "g0_fit_width, profile_bin_width, record_collisions, record_samples, record_gr, status, "
      "code_version, host, started_at, finished_at, sessions, steps, wall_seconds) VALUES ('" +
      run_id + "', 'synthetic', 89, " + std::to_string(nu) + ", " + std::to_string(nu) + ", " +
      std::to_string(mu) + ", " + std::to_string(gamma_dot) + ", " + std::to_string(tau) + ", " +
      (gamma_dot > 0 ? std::to_string(tau / (gamma_dot * gamma_dot)) : std::string("NULL")) +
      ", 'tau', 20.0, 0.01, '1', 0, 'capped', 0.01, 100, 1000, 20, 0, 0.25, 4.0, 0.01, 0.1, 5.0, "
      "1, 0, 0, 'complete', 'test', 'test', '2026-01-01T00:00:00Z', '2026-01-01T00:00:01Z', 1, "
      "1100, 1.0)");
  schema::Statement key = store.prepare("SELECT run FROM runs WHERE run_id = ?1");
  key.bind(1, std::string_view(run_id));
  if (!key.step()) throw std::runtime_error("synthetic run " + run_id + " was not inserted");
  return key.column_int(0);
}

}  // namespace spinshear::test_support
