#pragma once
// Helpers of the campaign-runner tests: temporary folders, small campaign files, the spinshear
// binary as a subprocess (also in a process group of its own, to SIGKILL it whole), and exact
// reads of stores and merged databases.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/process.hpp"
#include "../support/temp_dir.hpp"
#include "campaign_text.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner::testing {

namespace fs = std::filesystem;

/// A temporary folder named spinshear-runner-XXXXXX (tests/support/temp_dir.hpp).
class TempDir : public test_support::TempDir {
 public:
  TempDir() : test_support::TempDir("spinshear-runner") {}
};

using test_support::read_text;
using test_support::write_text;

/// A small campaign: L = 16-20, gamma_dot = 1e-2, strain windows, checkpoints every 0.2 s.
/// `grid` is the [[grid]] part and anything after it.
inline std::string campaign_text(const std::string& name, double measure_strain,
                                 const std::string& grid) {
  std::ostringstream t;
  t << "[campaign]\nname = \"" << name << "\"\nseed = 5\n\n"
    << "[scene]\nbox = 18.0\ndt = 0.01\nwarmup_strain = 0.5\nmeasure_strain = " << measure_strain
    << "\nsample_interval = 20\ngr_interval = 5\n"
    << "record = { collisions = true, samples = true, gr = true }\n"
    << "checkpoint_seconds = 0.2\n\n"
    << grid;
  return t.str();
}

struct Cli {
  int exit_code = -1;
  std::string out, err;
  std::string all() const { return out + err; }
};

/// Runs `spinshear ARGUMENTS` (a shell word list) to its end.
inline Cli spinshear(const std::string& arguments, const fs::path& scratch) {
  static int counter = 0;
  const fs::path out = scratch / ("cli-" + std::to_string(++counter) + ".out");
  const fs::path err = scratch / ("cli-" + std::to_string(counter) + ".err");
  const std::string command =
      std::string(SPINSHEAR_BINARY) + " " + arguments + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  Cli r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

// spinshear in the background: tests/support/process.hpp.
using test_support::Process;
using test_support::ProcessOptions;

/// spinshear in a process group of its own, so that a signal to the group reaches its children.
inline ProcessOptions own_group() {
  ProcessOptions options;
  options.own_process_group = true;
  return options;
}

/// Polls `condition` every 20 ms for at most `seconds`.
inline bool wait_until(const std::function<bool()>& condition, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return condition();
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

/// Every row of `table` with its run's run_id in place of the file's own keys, each value
/// exact (doubles as hexadecimal floats), sorted; `skip` names columns left out.
inline std::vector<std::string> table_rows(const fs::path& database, const std::string& table,
                                           const std::vector<std::string>& skip = {}) {
  schema::Store s(database, {.read_only = true, .create = false});
  std::vector<std::string> columns;
  {
    schema::Statement info = s.prepare("SELECT name FROM pragma_table_info(?) ORDER BY cid");
    info.bind(1, std::string_view(table));
    while (info.step()) {
      const std::string name = info.column_text(0);
      if (name == "run" || name == "collision_id") continue;
      if (std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
      columns.push_back(name);
    }
  }
  // Each column twice: its type, then its value, so that REAL values are compared exactly.
  std::string select = "SELECT r.run_id";
  for (const auto& c : columns) select += ", typeof(t.\"" + c + "\"), t.\"" + c + "\"";
  select += " FROM " + table + " AS t JOIN runs AS r ON r.run = t.run";
  schema::Statement q = s.prepare(select);
  std::vector<std::string> rows;
  while (q.step()) {
    std::string row = q.column_text(0);
    for (int k = 1; k + 1 < q.columns(); k += 2) {
      row += '|';
      const std::string type = q.column_text(k);
      if (type == "null") {
        row += "NULL";
      } else if (type == "real") {
        row += fmt::format("{:a}", q.column_double(k + 1));
      } else if (type == "blob") {
        row += "blob:" + std::to_string(q.column_blob(k + 1).size());
      } else {
        row += q.column_text(k + 1);
      }
    }
    rows.push_back(row);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

}  // namespace spinshear::runner::testing
