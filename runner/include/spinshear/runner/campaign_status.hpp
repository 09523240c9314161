#pragma once
// Where every run of a campaign folder stands: what `spinshear status` prints and
// spinshear.Campaign.status() returns (docs/python.md), gathered once here for both.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/slurm_backend.hpp"

namespace spinshear::runner {

/// One run: its campaign entry (null for a run folder the campaign does not have), its state,
/// and its scheduler task when the campaign went to Slurm.
struct StatusRow {
  const PlannedRun* run = nullptr;
  RunStatus status;
  std::optional<SchedulerTask> task;
};

struct CampaignStatus {
  /// The campaign's runs in its order, then the other run folders of DIR.
  std::vector<StatusRow> rows;
  /// What the folder told beyond the rows (stores adopted under the current identity).
  std::vector<std::string> notes;
  /// The state parameters that vary in the campaign beyond nu, mu, gamma_dot, tau~ and L.
  std::vector<const schema::Parameter*> varying;
  SchedulerView scheduler;
  std::size_t done = 0, running = 0, failed = 0, interrupted = 0, never_started = 0;
  std::size_t not_stationary = 0;   ///< complete runs whose window drifts (physics.md §13)
  std::size_t not_in_campaign = 0;  ///< run folders the campaign does not have
  double percent_done = 0;          ///< of the particle-steps
  double wall_seconds = 0;          ///< of the committed work in the stores
  std::uint64_t merged_runs = 0;    ///< complete runs in DIR/campaign.sqlite (0: none yet)
};

/// The status of every run in `dir`: the runs of `campaign` (null: the run folders only; the
/// stores it finds under an older identity are adopted into it) and the folders it lacks.
CampaignStatus campaign_status(const CampaignDir& dir, Campaign* campaign);

/// The shear strain of a run of the campaign at `step` (NaN for a run outside it).
double strain_at(const StatusRow& row, std::uint64_t step);

}  // namespace spinshear::runner
