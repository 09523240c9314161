// Collision tracking (physics.md §7) against a brute-force bookkeeping of every step's contacts:
// first and last steps, maximum overlap and the interference number n_int of every collision,
// across many rebuilds of the neighbour list.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "spinshear/engine/simulation.hpp"
#include "support/brute_force.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;

TEST(Tracking, FirstLastStepsAndInterferenceMatchABruteForceBookkeeping) {
  Scene s;
  s.nu = 0.75;  // dense: many multi-contact collisions
  s.box = 12.0;
  s.mu = 0.3;
  s.gamma_dot = 0.02;
  s.seed = 13;
  Simulation sim(s);
  sim.advance(500);
  Recorder recorder;
  sim.start_tracking(&recorder);

  struct Expected {
    std::uint64_t first_step;
    std::uint32_t interference = 0;
    double max_overlap = 0;
  };
  using Pair = std::pair<std::uint32_t, std::uint32_t>;
  std::set<Pair> touching;
  // Pairs touching when tracking begins are followed but not recorded.
  for (const auto& pair : test_support::brute_pairs(sim, 2.0)) touching.insert(pair);
  std::map<Pair, Expected> open;
  std::vector<std::pair<Pair, Expected>> finished;
  const std::uint64_t builds_before = sim.neighbour_list().builds();
  std::uint64_t builds_with_open_collisions = 0;
  for (int step = 0; step < 3000; ++step) {
    const std::uint64_t builds = sim.neighbour_list().builds();
    sim.advance(1);
    std::set<Pair> now;
    std::map<std::uint32_t, std::set<std::uint32_t>> neighbours;
    for (const auto& pair : test_support::brute_pairs(sim, 2.0)) {
      now.insert(pair);
      neighbours[pair.first].insert(pair.second);
      neighbours[pair.second].insert(pair.first);
    }
    for (const Pair& pair : touching)
      if (!now.count(pair)) {
        if (auto it = open.find(pair); it != open.end()) {
          finished.emplace_back(*it);
          open.erase(it);
        }
      }
    for (const Pair& pair : now) {
      if (!touching.count(pair)) open.emplace(pair, Expected{sim.step_count()});  // a new contact
      if (auto it = open.find(pair); it != open.end()) {
        std::set<std::uint32_t> others = neighbours[pair.first];
        others.insert(neighbours[pair.second].begin(), neighbours[pair.second].end());
        others.erase(pair.first);
        others.erase(pair.second);
        it->second.interference = std::max<std::uint32_t>(
            it->second.interference, static_cast<std::uint32_t>(others.size()));
        const auto& p = sim.particles();
        const auto d = sim.box().minimum_image(p.x[pair.second] - p.x[pair.first],
                                               p.y[pair.second] - p.y[pair.first], sim.offset());
        it->second.max_overlap =
            std::max(it->second.max_overlap, 2.0 - std::sqrt(d.dx * d.dx + d.dy * d.dy));
      }
    }
    if (sim.neighbour_list().builds() != builds && !open.empty()) ++builds_with_open_collisions;
    touching = now;
  }
  sim.stop_tracking();

  std::size_t complete = 0, with_interference = 0;
  std::map<std::pair<Pair, std::uint64_t>, const CollisionRecord*> recorded;
  for (const auto& r : recorder.records) recorded[{{r.i, r.j}, r.first_step}] = &r;
  for (const auto& [pair, expected] : finished) {
    auto it = recorded.find({pair, expected.first_step});
    ASSERT_NE(it, recorded.end()) << "collision " << pair.first << "," << pair.second << " at step "
                                  << expected.first_step << " not recorded";
    EXPECT_TRUE(it->second->complete);
    EXPECT_EQ(it->second->interference, expected.interference)
        << pair.first << "," << pair.second << " from step " << expected.first_step;
    EXPECT_NEAR(it->second->max_overlap, expected.max_overlap, 1e-12)
        << pair.first << "," << pair.second << " from step " << expected.first_step;
    ++complete;
    with_interference += expected.interference > 0;
  }
  EXPECT_EQ(recorder.records.size(), finished.size() + open.size());
  EXPECT_GT(complete, 100u);
  EXPECT_GT(with_interference, 20u) << "the test needs multi-contact collisions";
  // Open collisions are carried over every rebuild of the pair list.
  EXPECT_GT(sim.neighbour_list().builds() - builds_before, 20u);
  EXPECT_GT(builds_with_open_collisions, 20u);
  // Records arrive in the order the collisions ended.
  for (std::size_t k = 1; k < recorder.records.size(); ++k)
    EXPECT_LE(recorder.records[k - 1].last_step, recorder.records[k].last_step);
}

}  // namespace
}  // namespace spinshear::engine
