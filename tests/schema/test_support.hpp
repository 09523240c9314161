#pragma once
// Helpers of the store tests: small real runs and exact table dumps; temporary folders and
// subprocesses of the spinshear binary come from tests/support.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../support/process.hpp"
#include "../support/temp_dir.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/runner/run_row.hpp"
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

namespace spinshear::schema::testing {

namespace fs = std::filesystem;

/// A temporary folder named spinshear-schema-XXXXXX (tests/support/temp_dir.hpp).
class TempDir : public test_support::TempDir {
 public:
  TempDir() : test_support::TempDir("spinshear-schema") {}
};

/// A small, fast, sheared frictional scene (N = 89) that collides a lot.
inline RunSpec small_spec(double measure_strain = 1.0) {
  RunSpec spec;
  spec.scene.nu = 0.7;
  spec.scene.mu = 0.3;
  spec.scene.gamma_dot = 1e-2;
  spec.scene.box = 20.0;
  spec.scene.dt = 0.01;
  spec.scene.seed = 11;
  spec.protocol.warmup_steps = engine::steps_for(0.5, -1.0, spec.scene, "warmup");
  spec.protocol.measure_steps = engine::steps_for(measure_strain, -1.0, spec.scene, "measure");
  spec.protocol.sample_interval = 20;
  spec.protocol.gr_interval = 5;
  spec.record = {true, true, true};
  return spec;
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
       {"SELECT run_id, canonical, N, nu, status, steps, neighbour_builds FROM runs",
        "SELECT * FROM summaries ORDER BY run, observable",
        "SELECT * FROM run_results ORDER BY run", "SELECT * FROM samples ORDER BY run, step",
        "SELECT * FROM collisions ORDER BY collision_id",
        "SELECT * FROM pair_distribution ORDER BY run, bin",
        "SELECT * FROM profiles ORDER BY run, bin", "SELECT count(*) FROM checkpoints"}) {
    all.push_back(std::string("-- ") + sql);
    for (auto& row : dump(file, sql)) all.push_back(std::move(row));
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

// ---------------------------------------------------------------------------------------------
// Subprocesses of the spinshear binary and text files: tests/support/process.hpp.
using test_support::Process;
using test_support::ProcessOptions;
using test_support::ProcessResult;
using test_support::read_text;
using test_support::run_spinshear;
using test_support::write_text;

}  // namespace spinshear::schema::testing
