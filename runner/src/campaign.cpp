// What a campaign holds once read: its runs, their cost, and the seed every run derives.
#include "spinshear/runner/campaign.hpp"

#include <algorithm>
#include <cmath>

#include "spinshear/schema/numbers.hpp"

namespace spinshear::runner {

double PlannedRun::particle_steps() const {
  return static_cast<double>(particle_count()) * static_cast<double>(steps());
}

double Campaign::particle_steps() const {
  double total = 0.0;
  for (const auto& run : runs) total += run.particle_steps();
  return total;
}

std::vector<const schema::Parameter*> varying_parameters(const Campaign& campaign) {
  std::vector<const schema::Parameter*> varying;
  if (campaign.runs.empty()) return varying;
  for (const schema::Parameter* p : schema::state_parameters()) {
    if (p->axis || p->name == "box" || !p->stored) continue;
    const schema::ParameterValue first = p->stored(campaign.runs.front().spec);
    auto differs = [&](const PlannedRun& run) {
      return !schema::same_value(p->stored(run.spec), first);
    };
    if (std::any_of(campaign.runs.begin(), campaign.runs.end(), differs)) varying.push_back(p);
  }
  return varying;
}

std::string value_text(const schema::Parameter& p, const schema::RunSpec& spec) {
  const schema::ParameterValue value = p.stored(spec);
  if (const auto* x = std::get_if<double>(&value)) return schema::significant(*x, 6);
  if (const auto* t = std::get_if<std::string>(&value)) return *t;
  return schema::to_text(value);
}

std::uint64_t run_seed(std::uint64_t campaign_seed, std::uint64_t replica) {
  auto splitmix64 = [](std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  return splitmix64(splitmix64(campaign_seed) + replica);
}

}  // namespace spinshear::runner
