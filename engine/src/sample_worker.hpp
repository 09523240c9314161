#pragma once
// A thread beside the steps for a window sample's structure (ψ6 and g(r), physics.md §6): it
// computes them from a copy of the positions while the simulation advances to the next sample
// (protocol.cpp). One job at a time; an exception of a job is rethrown by wait().
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

namespace spinshear::engine {

class SampleWorker {
 public:
  SampleWorker() : thread_([this] { serve(); }) {}
  SampleWorker(const SampleWorker&) = delete;
  SampleWorker& operator=(const SampleWorker&) = delete;
  /// Finishes the job it holds, then ends the thread.
  ~SampleWorker() {
    {
      const std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  /// Hands over a job, after the previous one has finished.
  void start(std::function<void()> job) {
    wait();
    {
      const std::lock_guard lock(mutex_);
      job_ = std::move(job);
      busy_ = true;
    }
    wake_.notify_all();
  }
  /// Waits until the job handed over has finished; rethrows what it threw.
  void wait() {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return !busy_; });
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  void serve() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return busy_ || stopping_; });
      if (!busy_) return;
      std::function<void()> job = std::move(job_);
      lock.unlock();
      std::exception_ptr error;
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      error_ = error;
      busy_ = false;
      done_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::function<void()> job_;
  std::exception_ptr error_;
  bool busy_ = false, stopping_ = false;
  std::thread thread_;  // last: it starts once the rest is constructed
};

}  // namespace spinshear::engine
