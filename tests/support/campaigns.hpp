#pragma once
// Campaigns for the tests: small campaign files as text, campaigns parsed from text, the
// diagnostics they raise, and the helpers of the runner's end-to-end tests (a process group of
// its own, polling).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::test_support {

inline runner::Campaign parse(const std::string& text) {
  return runner::parse_campaign(text, "test.toml");
}

/// The diagnostics of a campaign that must fail.
inline std::vector<runner::Diagnostic> errors_of(const std::string& text) {
  try {
    parse(text);
  } catch (const runner::CampaignError& e) {
    EXPECT_FALSE(e.diagnostics().empty());
    return e.diagnostics();
  }
  ADD_FAILURE() << "the campaign was accepted:\n" << text;
  return {};
}

/// The one diagnostic about `key`; fails the test when there is none.
inline runner::Diagnostic error_about(const std::vector<runner::Diagnostic>& errors,
                                      const std::string& key) {
  for (const auto& d : errors)
    if (d.key == key) return d;
  std::string all;
  for (const auto& d : errors) all += d.to_string() + "\n";
  ADD_FAILURE() << "no error about " << key << "; the errors were:\n" << all;
  return {};
}

inline std::set<std::string> ids_of(const runner::Campaign& c) {
  std::set<std::string> ids;
  for (const auto& run : c.runs) ids.insert(run.id());
  return ids;
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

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

// ---------------------------------------------------------------------------------------------
// The runner's end-to-end tests: campaign files in a folder, status as JSON.

// Three quick runs (about 0.1 s each).
inline const std::string kQuickGrid =
    "[[grid]]\nnu = [0.5, 0.7]\nmu = 0.3\ngamma_dot = 1e-2\ntau_scaled = 0.0\n\n"
    "[[grid]]\nname = \"spun\"\nnu = 0.7\nmu = 0.3\ngamma_dot = 1e-2\ntau_scaled = 5.0\n";

// A sheared grid at μ = 0.3, γ̇ = 1e-2 over these ν (a TOML value: "0.5" or "[0.5, 0.6]").
inline std::string nu_grid(const std::string& nus) {
  return "[[grid]]\nnu = " + nus + "\nmu = 0.3\ngamma_dot = 1e-2\n";
}

// The campaign file NAME.toml in `folder`, of campaign_text's scene and this grid.
inline std::filesystem::path write_campaign(const TempDir& folder, const std::string& name,
                                            double measure_strain, const std::string& grid) {
  const std::filesystem::path file = folder / (name + ".toml");
  write_text(file, campaign_text(name, measure_strain, grid));
  return file;
}

inline nlohmann::json status_json(const std::filesystem::path& target,
                                  const std::filesystem::path& scratch) {
  const ProcessResult r = spinshear("status " + target.string() + " --json", scratch);
  EXPECT_EQ(r.exit_code, 0) << r.all();
  return nlohmann::json::parse(r.out);
}

inline std::map<std::string, nlohmann::json> runs_by_id(const nlohmann::json& status) {
  std::map<std::string, nlohmann::json> runs;
  for (const auto& run : status["runs"]) runs[run["id"].get<std::string>()] = run;
  return runs;
}

}  // namespace spinshear::test_support
