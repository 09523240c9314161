#include "plan_disk.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "spinshear/planning/disk_estimate.hpp"
#include "spinshear/schema/parameters.hpp"

namespace spinshear::apps {

namespace {
// Where the collisions' forecast comes from: the measured states, or the table of c(ν).
std::string rates_text(const runner::Campaign& campaign, const planning::CollisionRates* rates) {
  std::size_t recording = 0, measured = 0;
  for (const auto& run : campaign.runs) {
    if (!run.spec.record.collisions) continue;
    ++recording;
    measured += rates != nullptr && rates->covers(run);
  }
  if (recording == 0) return "no run records collisions";
  std::string text;
  if (measured > 0)
    text = fmt::format(
        "collisions of {} of the {} runs that record them from the rates measured for their "
        "states ({} throw-away runs in {:.3g} s: a warm-up of strain {:g}, or {:g} / nu where "
        "more, then the collisions of strain {:g} counted, in boxes of L = 30 or more that hold "
        "200 disks or more, at the run's own nu, mu, e, gamma_dot, dt and smallest and largest "
        "torque)",
        measured, recording, rates->measurements().size(), rates->seconds,
        planning::CollisionCalibration{}.warmup_strain,
        planning::CollisionCalibration{}.dilute_warmup,
        planning::CollisionCalibration{}.window_strain);
  if (measured < recording)
    text += fmt::format(
        "{}collisions of {} runs from the table c(nu) of mu = 0.3, tau = 0, gamma_dot = 5e-3{}",
        text.empty() ? "" : "; ", recording - measured,
        rates == nullptr ? " (no rates measured: --rate)" : " (no shear, or an initial state)");
  return text;
}
}  // namespace

void print_disk_plan(std::ostream& out, const runner::Campaign& campaign,
                     const planning::CollisionRates* rates) {
  const planning::DiskEstimate total = planning::estimate_disk(campaign, rates);
  double largest = 0;
  for (const auto& run : campaign.runs)
    largest = std::max(largest, planning::estimate_disk(run, rates).run_store_bytes);
  out << fmt::format(
      "\ndisk: about {} in the run stores (the largest {}), {} more {} ({:.3g} collisions, "
      "{:.3g} samples; {:.0f} B a collision in a store, {:.0f} B merged, {:.0f} B less without "
      "the energy books, {:.0f} B and {:.0f} B with record.collision_precision = \"double\"; "
      "`merge --prune` removes the stores once merged, "
      "and tables, fit, report, export and status read the folder without a merge)\n",
      schema::memory_text(total.run_store_bytes), schema::memory_text(largest),
      schema::memory_text(total.merged_bytes),
      campaign.merge ? "in the merged campaign.sqlite"
                     : "if `spinshear merge DIR` merges them for SQL (merge = false: `run` does "
                       "not)",
      total.collisions, total.samples, planning::kBytesPerCollision,
      planning::kMergedBytesPerCollision, planning::kUnbookedBytesSaved,
      planning::kDoubleBytesPerCollision,
      planning::kDoubleBytesPerCollision + planning::kIndexBytesPerCollision);
  out << "  " << rates_text(campaign, rates) << "\n";
  if (rates != nullptr)
    for (const auto& m : rates->measurements())
      out << fmt::format(
          "  nu = {:<6.4g} mu = {:<5.3g} e = {:<5.3g} gamma_dot = {:<8.3g} tau/gd2 = {:<7.4g} "
          "{:7.4g} collisions per disk per strain  (L = {:.4g}, N = {}, {} collisions, {:.2g} "
          "s)\n",
          m.nu, m.mu, m.restitution, m.gamma_dot, m.tau_scaled, m.per_disk_per_strain, m.box,
          static_cast<unsigned long long>(m.particles),
          static_cast<unsigned long long>(m.collisions), m.seconds);
}

nlohmann::json disk_plan_json(const runner::Campaign& campaign,
                              const planning::CollisionRates* rates) {
  const planning::DiskEstimate total = planning::estimate_disk(campaign, rates);
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : campaign.runs) {
    const planning::DiskEstimate e = planning::estimate_disk(run, rates);
    const bool measured = rates != nullptr && rates->covers(run);
    runs.push_back({{"id", run.id()},
                    {"collisions", e.collisions},
                    {"collision_rate", measured ? "measured" : "table"},
                    {"samples", e.samples},
                    {"store_bytes", e.run_store_bytes},
                    {"merged_bytes", e.merged_bytes}});
  }
  nlohmann::json measured = nlohmann::json::array();
  if (rates != nullptr)
    for (const auto& m : rates->measurements())
      measured.push_back({{"nu", m.nu},
                          {"mu", m.mu},
                          {"restitution", m.restitution},
                          {"gamma_dot", m.gamma_dot},
                          {"tau", m.tau},
                          {"box", m.box},
                          {"particles", m.particles},
                          {"warmup_strain", m.warmup_strain},
                          {"window_strain", m.window_strain},
                          {"collisions", m.collisions},
                          {"collisions_per_disk_per_strain", m.per_disk_per_strain},
                          {"seconds", m.seconds}});
  return {{"runs", std::move(runs)},
          {"merge", campaign.merge},
          {"collisions", total.collisions},
          {"collision_rates", std::move(measured)},
          {"collision_rates_method", rates_text(campaign, rates)},
          {"samples", total.samples},
          {"run_stores_bytes", total.run_store_bytes},
          {"campaign_database_bytes", total.merged_bytes},
          {"bytes_per_collision", planning::kBytesPerCollision},
          {"merged_bytes_per_collision", planning::kMergedBytesPerCollision},
          {"double_bytes_per_collision", planning::kDoubleBytesPerCollision},
          {"index_bytes_per_collision", planning::kIndexBytesPerCollision},
          {"bytes_per_sample", planning::kBytesPerSample}};
}

}  // namespace spinshear::apps
