#pragma once
// The problems of a campaign file: where each one is, which key, what is allowed; all of a
// file's problems are collected and thrown together, with "did you mean" for typos.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/schema/nearest_name.hpp"

namespace spinshear::runner {

/// One problem in a campaign file: where it is, which key, and what is allowed there.
struct Diagnostic {
  std::string file;
  std::uint32_t line = 0;  ///< 1-based; 0 when the problem has no place in the file
  std::string key;         ///< dotted path of the key, e.g. "grid.nu" or "override[2].set.box"
  std::string message;     ///< what is wrong and what is allowed

  /// "file:line: key: message" (the line is left out when it is 0, the key when empty).
  std::string to_string() const;
};

/// Thrown by load_campaign / parse_campaign with every problem found in the file, not just the
/// first; what() is one to_string() line per diagnostic.
class CampaignError : public std::runtime_error {
 public:
  explicit CampaignError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const noexcept { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

using schema::levenshtein;
using schema::nearest_name;

}  // namespace spinshear::runner
