#include "spinshear/runner/diagnostics.hpp"

#include <algorithm>

namespace spinshear::runner {

std::string Diagnostic::to_string() const {
  std::string text = file;
  if (line > 0) text.append(":").append(std::to_string(line));
  text += ": ";
  if (!key.empty()) text += key + ": ";
  return text + message;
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
