#pragma once
// Helpers of the runner tests: campaigns from text, and the diagnostics they raise.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "spinshear/runner/campaign.hpp"

namespace spinshear::runner::testing {

inline Campaign parse(const std::string& text) {
  return parse_campaign(text, "test.toml");
}

/// The diagnostics of a campaign that must fail.
inline std::vector<Diagnostic> errors_of(const std::string& text) {
  try {
    parse(text);
  } catch (const CampaignError& e) {
    EXPECT_FALSE(e.diagnostics().empty());
    return e.diagnostics();
  }
  ADD_FAILURE() << "the campaign was accepted:\n" << text;
  return {};
}

/// The one diagnostic about `key`; fails the test when there is none.
inline Diagnostic error_about(const std::vector<Diagnostic>& errors, const std::string& key) {
  for (const auto& d : errors)
    if (d.key == key) return d;
  std::string all;
  for (const auto& d : errors) all += d.to_string() + "\n";
  ADD_FAILURE() << "no error about " << key << "; the errors were:\n" << all;
  return {};
}

inline std::set<std::string> ids_of(const Campaign& c) {
  std::set<std::string> ids;
  for (const auto& run : c.runs) ids.insert(run.id());
  return ids;
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace spinshear::runner::testing
