#pragma once
// Helpers of the store tests: temporary folders, small real runs, exact table dumps and
// subprocesses of the spinshear binary.
#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>

#include "../support/temp_dir.hpp"
#include <signal.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "spinshear/schema/execute_run.hpp"
#include "spinshear/schema/run_spec.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema::testing {

namespace fs = std::filesystem;

/// A fresh folder under the system's temporary folder, removed (writable again) at the end.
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
    case SQLITE_NULL: return "NULL";
    case SQLITE_INTEGER: return std::to_string(sqlite3_column_int64(s, column));
    case SQLITE_FLOAT: {
      char text[64];
      std::snprintf(text, sizeof text, "%a", sqlite3_column_double(s, column));
      return text;
    }
    case SQLITE_BLOB: return "blob:" + std::to_string(sqlite3_column_bytes(s, column));
    default: return std::string(reinterpret_cast<const char*>(sqlite3_column_text(s, column)));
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
        "SELECT * FROM pair_distribution ORDER BY run, bin", "SELECT * FROM profiles ORDER BY run, bin",
        "SELECT count(*) FROM checkpoints"}) {
    all.push_back(std::string("-- ") + sql);
    for (auto& row : dump(file, sql)) all.push_back(std::move(row));
  }
  return all;
}

inline std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_file(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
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
// Subprocesses of the spinshear binary

struct ProcessOptions {
  std::optional<rlim_t> file_size_limit;  ///< RLIMIT_FSIZE in bytes (SIGXFSZ ignored)
  bool drop_privileges = false;           ///< run as nobody (when we are root)
};

struct ProcessResult {
  int exit_code = -1;  ///< -1 when killed by a signal
  int signal = 0;
  std::string out, err;
};

class Process {
 public:
  Process(const std::vector<std::string>& arguments, const fs::path& folder,
          const ProcessOptions& options = {})
      : out_(folder / ("out-" + std::to_string(counter()++))), err_(out_.string() + ".err") {
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int out = open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(out, 1);
      dup2(err, 2);
      if (options.file_size_limit) {
        signal(SIGXFSZ, SIG_IGN);  // a write beyond the limit fails with EFBIG instead
        rlimit limit{*options.file_size_limit, *options.file_size_limit};
        setrlimit(RLIMIT_FSIZE, &limit);
      }
      if (options.drop_privileges && geteuid() == 0) {
        if (setgroups(0, nullptr) != 0 || setgid(65534) != 0 || setuid(65534) != 0) _exit(120);
      }
      std::vector<char*> argv;
      std::string binary = SPINSHEAR_BINARY;
      argv.push_back(binary.data());
      std::vector<std::string> copy = arguments;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(binary.c_str(), argv.data());
      _exit(127);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      wait();
    }
  }
  pid_t pid() const { return pid_; }
  void signal_it(int signal) { kill(pid_, signal); }
  ProcessResult wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    waited_ = true;
    ProcessResult r;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    r.out = read_file(out_);
    r.err = read_file(err_);
    return r;
  }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  fs::path out_, err_;
  pid_t pid_ = -1;
  bool waited_ = false;
};

inline ProcessResult run_spinshear(const std::vector<std::string>& arguments, const fs::path& folder,
                                   const ProcessOptions& options = {}) {
  Process p(arguments, folder, options);
  return p.wait();
}

}  // namespace spinshear::schema::testing
