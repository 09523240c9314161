#include "plan_disk.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "spinshear/planning/disk_estimate.hpp"
#include "spinshear/schema/parameters.hpp"

namespace spinshear::apps {

void print_disk_plan(std::ostream& out, const runner::Campaign& campaign) {
  const planning::DiskEstimate total = planning::estimate_disk(campaign);
  double largest = 0;
  for (const auto& run : campaign.runs)
    largest = std::max(largest, planning::estimate_disk(run).run_store_bytes);
  out << fmt::format(
      "\ndisk: about {} in the run stores (the largest {}), {} more in the merged "
      "campaign.sqlite ({:.3g} collisions, {:.3g} samples; {:.0f} B a collision in a store, "
      "{:.0f} B more merged; `merge --prune` removes the stores once merged)\n",
      schema::memory_text(total.run_store_bytes), schema::memory_text(largest),
      schema::memory_text(total.merged_bytes), total.collisions, total.samples,
      planning::kBytesPerCollision, planning::kIndexBytesPerCollision);
}

nlohmann::json disk_plan_json(const runner::Campaign& campaign) {
  const planning::DiskEstimate total = planning::estimate_disk(campaign);
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : campaign.runs) {
    const planning::DiskEstimate e = planning::estimate_disk(run);
    runs.push_back({{"id", run.id()},
                    {"collisions", e.collisions},
                    {"samples", e.samples},
                    {"store_bytes", e.run_store_bytes},
                    {"merged_bytes", e.merged_bytes}});
  }
  return {{"runs", std::move(runs)},
          {"collisions", total.collisions},
          {"samples", total.samples},
          {"run_stores_bytes", total.run_store_bytes},
          {"campaign_database_bytes", total.merged_bytes},
          {"bytes_per_collision", planning::kBytesPerCollision},
          {"index_bytes_per_collision", planning::kIndexBytesPerCollision},
          {"bytes_per_sample", planning::kBytesPerSample}};
}

}  // namespace spinshear::apps
