#pragma once
// The disk part of `spinshear plan`: each run's store and the campaign's total
// (planning/disk_estimate.hpp), printed after the cost table and under "disk" in the JSON.
#include <nlohmann/json.hpp>
#include <ostream>

#include "spinshear/runner/campaign.hpp"

namespace spinshear::apps {

void print_disk_plan(std::ostream& out, const runner::Campaign& campaign);
nlohmann::json disk_plan_json(const runner::Campaign& campaign);

}  // namespace spinshear::apps
