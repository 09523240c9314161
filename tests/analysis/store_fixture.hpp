#pragma once
// Helpers of the analysis tests that read stores: temporary folders, tiny real runs executed into
// run stores and merged into a campaign database, a store with synthetic rows written by plain
// SQL, CSV parsing and subprocesses of the spinshear binary.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../support/process.hpp"
#include "../support/temp_dir.hpp"
#include "spinshear/engine/protocol.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/run_spec.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::analysis::testing {

namespace fs = std::filesystem;

/// A temporary folder named spinshear-analysis-XXXXXX (tests/support/temp_dir.hpp).
class TempDir : public test_support::TempDir {
 public:
  TempDir() : test_support::TempDir("spinshear-analysis") {}
};

/// A tiny sheared frictional run (L = 20) that records everything: collisions, samples, g(r).
inline schema::RunSpec tiny_spec(double nu, double mu, double gamma_dot, double tau_scaled,
                                 double measure_strain = 1.5) {
  schema::RunSpec spec;
  spec.scene.nu = nu;
  spec.scene.mu = mu;
  spec.scene.gamma_dot = gamma_dot;
  spec.scene.tau = tau_scaled * gamma_dot * gamma_dot;
  spec.torque_form = schema::TorqueForm::tau_scaled;
  spec.scene.box = 20.0;
  spec.scene.dt = 0.01;
  spec.scene.seed = 7;
  spec.protocol.warmup_steps = engine::steps_for(0.5, -1.0, spec.scene, "warmup");
  spec.protocol.measure_steps = engine::steps_for(measure_strain, -1.0, spec.scene, "measure");
  spec.protocol.sample_interval = 20;
  spec.protocol.gr_interval = 5;
  spec.record = {true, false, true};
  return spec;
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

// ---------------------------------------------------------------------------------------------
// CSV files as written by analysis::write_csv

struct Csv {
  std::vector<std::string> comments;  ///< the "# ..." lines, without "# "
  std::vector<std::string> header;    ///< column names
  std::vector<std::string> units;     ///< from the "# units:" line, one per column
  std::vector<std::vector<std::string>> rows;

  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::out_of_range("no column " + name);
  }
  std::string cell(std::size_t row, const std::string& name) const {
    return rows.at(row).at(column(name));
  }
  double number(std::size_t row, const std::string& name) const {
    const std::string text = cell(row, name);
    if (text.empty()) return std::nan("");
    std::size_t used = 0;
    const double x = std::stod(text, &used);
    if (used != text.size()) throw std::runtime_error("not a number: " + text);
    return x;
  }
};

inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(cell);
  return cells;
}

inline Csv read_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  Csv csv;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# ", 0) == 0) {
      csv.comments.push_back(line.substr(2));
      if (line.rfind("# units: ", 0) == 0) csv.units = split_csv_line(line.substr(9));
    } else if (csv.header.empty()) {
      csv.header = split_csv_line(line);
    } else {
      csv.rows.push_back(split_csv_line(line));
    }
  }
  return csv;
}

// Subprocesses of the spinshear binary and text files: tests/support/process.hpp.
using test_support::ProcessOptions;
using test_support::ProcessResult;
using test_support::read_text;
using test_support::run_spinshear;

}  // namespace spinshear::analysis::testing
