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
      "campaign.sqlite ({:.3g} collisions, {:.3g} samples; {:.0f} B a collision in a store and "
      "merged, {:.0f} B and {:.0f} B with record.collision_precision = \"double\"; `merge "
      "--prune` removes the stores once merged, and tables, fit and report read the folder "
      "without a merge)\n",
      schema::memory_text(total.run_store_bytes), schema::memory_text(largest),
      schema::memory_text(total.merged_bytes), total.collisions, total.samples,
      planning::kBytesPerCollision, planning::kDoubleBytesPerCollision,
      planning::kDoubleBytesPerCollision + planning::kIndexBytesPerCollision);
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
          {"double_bytes_per_collision", planning::kDoubleBytesPerCollision},
          {"index_bytes_per_collision", planning::kIndexBytesPerCollision},
          {"bytes_per_sample", planning::kBytesPerSample}};
}

}  // namespace spinshear::apps
