#pragma once
// spinshear plan FILE --tolerance 5%: per grid point the cheapest Δt, L, warm-up and window that
// the measured accuracy model (campaigns/accuracy-model.toml, docs/accuracy.md) says reach the
// tolerance on the figures' quantities, beside the file's own settings; --write FILE writes the
// campaign with those settings as overrides.
#include <filesystem>
#include <iosfwd>
#include <string>

#include "spinshear/analysis/accuracy_model.hpp"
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

/// One grid point's proposal.
struct ToleranceProposal {
  const runner::PlannedRun* run = nullptr;  ///< the point's first replica
  std::size_t replicas = 1;
  std::string states;   ///< the model states it was judged by
  bool covered = true;  ///< false: no model state applies, the file's settings are kept
  bool sheared = true;
  std::string note;
  double dt = 0, box = 0, warmup = 0, window = 0;  ///< proposed (strain; time when γ̇ = 0)
  double worst_error = 0;  ///< the largest e_q / tol_q of the proposal (≤ 1)
  std::string worst_quantity;
  double file_worst_error = 0;           ///< the same for the file's settings
  double file_seconds = 0, seconds = 0;  ///< CPU seconds of all replicas
  double file_particle_steps = 0, particle_steps = 0;
};

/// `confidence`: the statistical error counts at that many standard errors.
std::vector<ToleranceProposal> propose(const runner::Campaign& campaign,
                                       const analysis::AccuracyModel& model, double tolerance,
                                       double confidence);

/// Prints the proposals (and writes the campaign when asked).
void plan_to_tolerance(std::ostream& out, const runner::Campaign& campaign,
                       const ToleranceOptions& options);

/// The campaign file's text with the proposals appended as [[override]] blocks and the
/// campaign named after `name`.
std::string adjusted_campaign_text(const std::string& original,
                                   const std::vector<ToleranceProposal>& proposals,
                                   const std::string& name, double tolerance, double confidence,
                                   const std::string& model_file);

}  // namespace spinshear::apps
