#pragma once
// What the threaded step keeps between steps (docs/engine.md, threads): the team, the pair
// partition and the per-range results of a step.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "force_loop.hpp"
#include "spinshear/engine/simulation.hpp"
#include "thread_team.hpp"

namespace spinshear::engine {

struct Simulation::ThreadedForces {
  explicit ThreadedForces(unsigned threads) : team(threads) {}
  ThreadTeam team;
  forces::PairPartition partition;
  std::vector<std::size_t> tracked;   ///< touching pairs noted for tracking, per range
  std::vector<std::size_t> touching;  ///< touching pairs, per range (the contacts' memory)
  std::vector<std::uint8_t> finite;
  std::vector<double> max_sq;
};

}  // namespace spinshear::engine
