#pragma once
// The tolerance part of `spinshear plan FILE --tolerance 5%`: the options, and the proposals of
// planning/tolerance_plan.hpp printed as a table beside the file's settings (and the adjusted
// campaign written with --write FILE).
#include <filesystem>
#include <iosfwd>
#include <string>

#include "spinshear/runner/campaign.hpp"

namespace spinshear::apps {

struct ToleranceOptions {
  double tolerance = 0.05;      ///< base: on σ̃_±, p̃, Φ̃, T̃, g0; β_eff gets twice it
  double confidence = 1.0;      ///< standard errors of the statistical term (--confidence)
  std::filesystem::path model;  ///< the accuracy model file
  std::filesystem::path write;  ///< when not empty, write the adjusted campaign here
  bool summary = false;         ///< only the totals
};

/// "5%" or "0.05" as 0.05; throws CLI::ValidationError naming --tolerance otherwise.
double parse_tolerance(const std::string& text);

/// "5%" or "0.05" as 0.05; throws CLI::ValidationError naming --tolerance otherwise.
double parse_tolerance(const std::string& text);

/// Prints the proposals (and writes the campaign when asked).
void plan_to_tolerance(std::ostream& out, const runner::Campaign& campaign,
                       const ToleranceOptions& options);

}  // namespace spinshear::apps
