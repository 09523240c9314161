#pragma once
// The disk part of `spinshear plan`: each run's store and the campaign's total
// (planning/disk_estimate.hpp), printed after the cost table and under "disk" in the JSON.
#include <nlohmann/json.hpp>
#include <ostream>

#include "spinshear/planning/collision_rates.hpp"
#include "spinshear/runner/campaign.hpp"

namespace spinshear::apps {

/// `rates`: the collision rates measured for the campaign's states (null with --rate: the table
/// c(ν) for every run).
void print_disk_plan(std::ostream& out, const runner::Campaign& campaign,
                     const planning::CollisionRates* rates);
nlohmann::json disk_plan_json(const runner::Campaign& campaign,
                              const planning::CollisionRates* rates);

}  // namespace spinshear::apps
