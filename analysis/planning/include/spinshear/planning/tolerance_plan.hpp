#pragma once
// Planning to a tolerance (`spinshear plan FILE --tolerance 5%`): per grid point the cheapest Δt,
// L, warm-up and window that the measured accuracy model (campaigns/accuracy-model.toml,
// docs/accuracy.md) says reach the tolerance on the figures' quantities, beside the file's own
// settings, and the campaign file with those settings as overrides.
#include <string>
#include <vector>

#include "spinshear/planning/accuracy_model.hpp"
#include "spinshear/runner/campaign.hpp"

namespace spinshear::planning {

/// One grid point's proposal.
struct ToleranceProposal {
  const runner::PlannedRun* run = nullptr;  ///< the point's first replica
  std::size_t replicas = 1;
  std::string states;   ///< the model states it was judged by
  bool covered = true;  ///< false: no model state applies, the file's settings are kept
  bool sheared = true;
  std::string note;
  /// How far the point lies from the states it was judged by, one sentence each (another e, μ
  /// beyond the measured μ of that density, ν outside the measured densities): the model's laws
  /// are extrapolated there.
  std::vector<std::string> warnings;
  double dt = 0, box = 0, warmup = 0, window = 0;  ///< proposed (strain; time when γ̇ = 0)
  double worst_error = 0;  ///< the largest e_q / tol_q of the proposal (≤ 1)
  std::string worst_quantity;
  double file_worst_error = 0;           ///< the same for the file's settings
  double file_seconds = 0, seconds = 0;  ///< CPU seconds of all replicas
  double file_particle_steps = 0, particle_steps = 0;
};

/// The proposals of every grid point of `campaign` (its first replica each) to `tolerance`
/// (the base tolerance; β_eff gets twice it) by `model`; `confidence`: the statistical error
/// counts at that many standard errors.
std::vector<ToleranceProposal> propose(const runner::Campaign& campaign, const AccuracyModel& model,
                                       double tolerance, double confidence);

/// The campaign file's text with the proposals appended as [[override]] blocks and the
/// campaign named after `name`.
std::string adjusted_campaign_text(const std::string& original,
                                   const std::vector<ToleranceProposal>& proposals,
                                   const std::string& name, double tolerance, double confidence,
                                   const std::string& model_file);

/// "1 standard error", "1.5 standard errors".
std::string standard_errors(double confidence);

}  // namespace spinshear::planning
