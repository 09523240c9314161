// What a campaign holds once read: its runs, their cost, and the seed every run derives.
#include "spinshear/runner/campaign.hpp"

namespace spinshear::runner {

double PlannedRun::particle_steps() const {
  return static_cast<double>(particle_count()) * static_cast<double>(steps());
}

double Campaign::particle_steps() const {
  double total = 0.0;
  for (const auto& run : runs) total += run.particle_steps();
  return total;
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
