#include "thread_team.hpp"

namespace spinshear::engine {

namespace {
// A wait first spins (the partner is usually microseconds away), then yields its core between
// looks (on a busy machine the thread it waits for may be queued on this very core), then
// sleeps (a partner descheduled for long, or a team that is idle between steps of the caller).
constexpr unsigned kSpins = 100;
constexpr unsigned kYields = 1000;

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
}  // namespace

ThreadTeam::ThreadTeam(unsigned size) : size_(size < 1 ? 1 : size) {
  workers_.reserve(size_ - 1);
  for (unsigned rank = 1; rank < size_; ++rank) workers_.emplace_back([this, rank] { work(rank); });
}

ThreadTeam::~ThreadTeam() {
  stopping_ = true;
  generation_.fetch_add(1);
  wake(generation_);
  for (std::thread& worker : workers_) worker.join();
}

// Every change to a word the team waits on, and the count of sleepers, are sequentially
// consistent: either a waiter's count is seen by wake, or the waiter sees the change.
template <class Ready>
void ThreadTeam::await(const std::atomic<std::uint32_t>& word, Ready ready) {
  for (unsigned k = 0; k < kSpins; ++k) {
    if (ready(word.load(std::memory_order_acquire))) return;
    relax();
  }
  for (unsigned k = 0; k < kYields; ++k) {
    if (ready(word.load(std::memory_order_acquire))) return;
    std::this_thread::yield();
  }
  sleepers_.fetch_add(1);
  for (std::uint32_t value; !ready(value = word.load());) word.wait(value);
  sleepers_.fetch_sub(1);
}

void ThreadTeam::wake(std::atomic<std::uint32_t>& word) {
  if (sleepers_.load() != 0) word.notify_all();
}

void ThreadTeam::launch_and_join() {
  if (size_ == 1) {
    invoke_(job_, 0);
    return;
  }
  pending_.store(size_ - 1);
  generation_.fetch_add(1);
  wake(generation_);
  invoke_(job_, 0);
  await(pending_, [](std::uint32_t pending) { return pending == 0; });
}

void ThreadTeam::work(unsigned rank) {
  std::uint32_t seen = 0;
  for (;;) {
    await(generation_, [seen](std::uint32_t generation) { return generation != seen; });
    seen = generation_.load();
    if (stopping_) return;
    invoke_(job_, rank);
    if (pending_.fetch_sub(1) == 1) wake(pending_);
  }
}

void ThreadTeam::barrier() {
  if (size_ == 1) return;
  const std::uint32_t generation = barrier_generation_.load();
  if (arrived_.fetch_add(1) + 1 == size_) {
    arrived_.store(0);
    barrier_generation_.fetch_add(1);
    wake(barrier_generation_);
    return;
  }
  await(barrier_generation_, [generation](std::uint32_t now) { return now != generation; });
}

}  // namespace spinshear::engine
