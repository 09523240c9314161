#include "spinshear/runner/diagnostics.hpp"

#include <algorithm>

#include "spinshear/runner/campaign_dir.hpp"

namespace spinshear::runner {

std::string Diagnostic::to_string() const {
  // One line each, whatever the file holds: a key or a value with an escape or a line break is
  // written out (printable), never printed raw to the terminal.
  std::string text = printable(file);
  if (line > 0) text.append(":").append(std::to_string(line));
  text += ": ";
  if (!key.empty()) text += printable(key) + ": ";
  return text + printable(message);
}

namespace {
std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (const auto& d : diagnostics) {
    if (!text.empty()) text += "\n";
    text += d.to_string();
  }
  return text;
}
}  // namespace

CampaignError::CampaignError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

}  // namespace spinshear::runner
