// The thread team of the threaded step: every rank runs once per run, a barrier publishes what
// the ranks wrote before it, and a team that has slept between runs (its waits gave up their
// cores) wakes for the next one.
#include "thread_team.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace spinshear::engine {
namespace {

// Phase 1 writes the run's number into the rank's slot, phase 2 reads every slot: a slot not
// yet written, or a rank run twice or never, is counted.
std::size_t faults_of(ThreadTeam& team, std::size_t runs) {
  const unsigned size = team.size();
  std::vector<std::size_t> slot(size, 0);
  std::vector<std::size_t> calls(size, 0);
  std::atomic<std::size_t> faults{0};
  for (std::size_t run = 1; run <= runs; ++run) {
    team.run([&](unsigned rank) {
      ++calls[rank];
      slot[rank] = run;
      team.barrier();
      for (unsigned other = 0; other < size; ++other)
        if (slot[other] != run) ++faults;
      team.barrier();  // nobody writes the next run's slot before all have read this one's
    });
    for (unsigned rank = 0; rank < size; ++rank)
      if (calls[rank] != run) ++faults;
  }
  return faults.load();
}

TEST(ThreadTeam, EveryRankRunsOnceAndABarrierPublishesWhatCameBefore) {
  for (unsigned size : {1u, 2u, 3u, 4u}) {
    ThreadTeam team(size);
    EXPECT_EQ(team.size(), size);
    EXPECT_EQ(faults_of(team, 3000), 0u) << size << " ranks";
  }
}

TEST(ThreadTeam, ATeamThatSleptBetweenRunsWakesForTheNext) {
  ThreadTeam team(3);
  for (int pause = 0; pause < 3; ++pause) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // past the spin: asleep
    EXPECT_EQ(faults_of(team, 20), 0u) << "after pause " << pause;
  }
}

TEST(ThreadTeam, ZeroRanksMeansOne) {
  ThreadTeam team(0);
  EXPECT_EQ(team.size(), 1u);
  unsigned called = 0;
  team.run([&](unsigned rank) {
    EXPECT_EQ(rank, 0u);
    team.barrier();
    ++called;
  });
  EXPECT_EQ(called, 1u);
}

}  // namespace
}  // namespace spinshear::engine
