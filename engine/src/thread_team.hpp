#pragma once
// A fixed team of threads for the short parallel regions of a step (docs/engine.md, threads).
// A wait spins for a few tens of microseconds and then sleeps in the kernel (a futex, through
// std::atomic::wait). On a busy machine a waiting thread so gives its core to the thread it
// waits for instead of spinning through that thread's time slice, which is what libgomp's
// default policy does and what made OpenMP regions 60x slower than one thread under load; its
// policy can only be changed through the environment before the program starts.
#include <atomic>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <vector>

namespace spinshear::engine {

class ThreadTeam {
 public:
  /// `size` ranks: the calling thread is rank 0, and size − 1 workers are started.
  explicit ThreadTeam(unsigned size);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  unsigned size() const { return size_; }

  /// Calls body(rank) once for every rank, rank 0 on the calling thread, and returns when all
  /// have returned. The body must not throw.
  template <class Body>
  void run(Body&& body) {
    job_ = static_cast<void*>(&body);
    invoke_ = [](void* job, unsigned rank) {
      (*static_cast<std::remove_reference_t<Body>*>(job))(rank);
    };
    launch_and_join();
  }

  /// Inside run: returns when every rank has arrived.
  void barrier();

 private:
  void launch_and_join();
  void work(unsigned rank);
  /// Waits until ready(word) holds: spins, then sleeps.
  template <class Ready>
  void await(const std::atomic<std::uint32_t>& word, Ready ready);
  /// Wakes the sleepers of `word` after it changed (no system call when nobody sleeps).
  void wake(std::atomic<std::uint32_t>& word);

  unsigned size_;
  std::vector<std::thread> workers_;
  std::atomic<std::uint32_t> generation_{0};  ///< one more for every run (and for the stop)
  std::atomic<std::uint32_t> pending_{0};     ///< workers still in the current run
  std::atomic<std::uint32_t> arrived_{0};     ///< ranks at the current barrier
  std::atomic<std::uint32_t> barrier_generation_{0};
  std::atomic<std::uint32_t> sleepers_{0};
  void* job_ = nullptr;
  void (*invoke_)(void*, unsigned) = nullptr;
  bool stopping_ = false;
};

}  // namespace spinshear::engine
