#include "spinshear/schema/record_queue.hpp"

#include <utility>

namespace spinshear::schema {

RecordQueue::RecordQueue(RunWriter& writer, std::size_t batch, std::size_t max_batches)
    : writer_(writer),
      batch_(std::max<std::size_t>(1, batch)),
      max_batches_(std::max<std::size_t>(1, max_batches)),
      thread_([this] { run(); }) {}

RecordQueue::~RecordQueue() {
  stop();
}

void RecordQueue::on_collision(const engine::CollisionRecord& record) {
  current_.on_collision(record);
  ++since_checkpoint_;
  if (current_.records() >= batch_) flush_batch();
}

void RecordQueue::add(const engine::Sample& sample) {
  current_.add(sample);
  ++since_checkpoint_;
  if (current_.records() >= batch_) flush_batch();
}

void RecordQueue::flush_batch() {
  Job job;
  {
    std::lock_guard lock(mutex_);
    if (!spare_.empty()) {
      job.records.swap(spare_.back());
      spare_.pop_back();
    }
  }
  job.records.swap(current_);
  push(std::move(job));
}

void RecordQueue::checkpoint(std::vector<std::uint8_t> engine_state, const Progress& progress,
                             RunStatus status, bool wait) {
  Job job;
  job.records.swap(current_);
  job.checkpoint = true;
  job.engine_state = std::move(engine_state);
  job.progress = progress;
  job.status = status;
  push(std::move(job));
  since_checkpoint_ = 0;
  if (wait) drain();
}

void RecordQueue::write(std::function<void(Store&)> job) {
  Job queued;
  queued.records.swap(current_);
  queued.write = std::move(job);
  push(std::move(queued));
}

void RecordQueue::push(Job job) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < max_batches_ || failure_; });
  if (failure_) std::rethrow_exception(failure_);
  queue_.push_back(std::move(job));
  changed_.notify_all();
}

void RecordQueue::drain() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || failure_; });
  if (failure_) std::rethrow_exception(failure_);
}

void RecordQueue::stop() noexcept {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    queue_.clear();  // after a failure of the run: nothing queued is committed anyway
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

// The writer thread: the jobs in order; after a failure it discards the rest (the transaction
// of the records since the last checkpoint was rolled back) and the engine's thread throws.
void RecordQueue::run() {
  for (;;) {
    Job job;
    bool work = false;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty() || stopping_; });
      if (queue_.empty()) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      work = !failure_;
      busy_ = work;
    }
    if (work) {
      try {
        writer_.write_records(job.records);
        if (job.write) job.write(writer_.store());
        if (job.checkpoint) writer_.commit_checkpoint(job.engine_state, job.progress, job.status);
      } catch (...) {
        writer_.abandon();
        std::lock_guard lock(mutex_);
        failure_ = std::current_exception();
      }
    }
    job.records.clear();
    {
      std::lock_guard lock(mutex_);
      busy_ = false;
      if (spare_.size() < max_batches_) spare_.push_back(std::move(job.records));
    }
    changed_.notify_all();
  }
}

}  // namespace spinshear::schema
