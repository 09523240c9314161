// Where every run of a campaign folder stands (campaign_status.hpp).
#include "spinshear/runner/campaign_status.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <set>

#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

namespace {

std::uint64_t merged_runs(const std::filesystem::path& database) {
  if (!std::filesystem::exists(database)) return 0;
  try {
    schema::Store store(database, {.read_only = true, .create = false});
    return static_cast<std::uint64_t>(schema::count_runs(store, schema::RunStatus::complete));
  } catch (const std::exception&) {
    return 0;  // a database being written for the first time, or damaged: none merged yet
  }
}

}  // namespace

double strain_at(const StatusRow& row, std::uint64_t step) {
  if (row.run == nullptr) return NAN;
  return row.run->spec.scene.gamma_dot * row.run->spec.scene.dt * static_cast<double>(step);
}

CampaignStatus campaign_status(const CampaignDir& dir, Campaign* campaign) {
  CampaignStatus status;
  std::set<std::string> known;
  if (campaign != nullptr) {
    for (auto& notice : adopt_stored_runs(dir, *campaign)) status.notes.push_back(notice);
    status.varying = varying_parameters(*campaign);
    for (const auto& run : campaign->runs) {
      status.rows.push_back({&run, inspect_run(dir, run), std::nullopt});
      known.insert(run.id());
    }
  }
  for (const auto& id : dir.run_ids()) {
    if (known.contains(id)) continue;
    status.rows.push_back({nullptr, inspect_run(dir, id), std::nullopt});
    ++status.not_in_campaign;
  }
  status.scheduler = scheduler_view(dir);
  for (auto& row : status.rows) {
    auto it = status.scheduler.tasks.find(row.status.id);
    if (it != status.scheduler.tasks.end()) row.task = it->second;
  }

  double steps_done = 0, steps_total = 0;
  for (const auto& row : status.rows) {
    const auto& s = row.status;
    switch (s.state) {
      case RunState::complete:
        ++status.done;
        if (!s.drift.empty()) ++status.not_stationary;
        break;
      case RunState::running:
        ++status.running;
        break;
      case RunState::failed:
        ++status.failed;
        break;
      case RunState::interrupted:
      case RunState::grows:
        ++status.interrupted;
        break;
      case RunState::never_started:
        ++status.never_started;
        break;
    }
    const double weight = static_cast<double>(s.particles);
    steps_done += weight * static_cast<double>(std::min(s.steps, s.total_steps));
    steps_total += weight * static_cast<double>(s.total_steps);
    status.wall_seconds += s.wall_seconds;
  }
  status.percent_done = steps_total > 0 ? 100.0 * steps_done / steps_total : 0.0;
  status.merged_runs = merged_runs(dir.campaign_db());
  return status;
}

}  // namespace spinshear::runner
