#include "spinshear/schema/record_queue.hpp"

#include <sqlite3.h>

#include <utility>

namespace spinshear::schema {

RecordQueue::RecordQueue(RunWriter& writer, std::size_t batch, std::size_t max_batches)
    : writer_(writer),
      batch_(std::max<std::size_t>(1, batch)),
      max_batches_(std::max<std::size_t>(1, max_batches)) {
  open_log_copier();
  thread_ = std::thread([this] { run(); });
}

// A commit in WAL mode leaves its pages in the log; SQLite copies them into the store file at
// the commit that leaves 1000 pages or more there, on the committing connection. Here the
// writer thread's own connection copies them instead, after each of its commits (a batch, a
// checkpoint) that leaves as many, as a passive checkpoint: while the engine steps, and never
// waiting for the run's connection, which writes on (at the end of a run, its results). A smaller
// log waits, as with SQLite's own copy, for a later commit or the close: each copy syncs the log
// and the file. Without that connection, SQLite copies at the commits as before.
void RecordQueue::open_log_copier() {
  Store& store = writer_.store();
  if (store.read_only()) return;
  Statement pages = store.prepare("PRAGMA wal_autocheckpoint");
  autocheckpoint_pages_ = pages.step() ? static_cast<int>(pages.column_int(0)) : 0;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(store.path().c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK ||
      sqlite3_exec(db, "PRAGMA synchronous = NORMAL; PRAGMA schema_version", nullptr, nullptr,
                   nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return;
  }
  // In place of SQLite's own hook (which is its autocheckpoint): the log's pages at each commit.
  sqlite3_wal_hook(
      store.handle(),
      [](void* queue, sqlite3*, const char*, int in_log) {
        static_cast<RecordQueue*>(queue)->log_pages_.store(in_log, std::memory_order_relaxed);
        return SQLITE_OK;
      },
      this);
  log_copier_ = db;
}

void RecordQueue::copy_log(bool whole) noexcept {
  // What it cannot copy now (another checkpoint under way, a full disk) stays in the log for
  // the next commit's copy or the close's: nothing is lost, and the next write reports a full
  // disk as a write.
  if (log_copier_ != nullptr && autocheckpoint_pages_ > 0 &&
      log_pages_.load(std::memory_order_relaxed) >= (whole ? 1 : autocheckpoint_pages_))
    sqlite3_wal_checkpoint_v2(log_copier_, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
}

void RecordQueue::close_log_copier() noexcept {
  if (log_copier_ == nullptr) return;
  sqlite3_close(log_copier_);
  log_copier_ = nullptr;
  // Sets SQLite's own hook again.
  sqlite3_wal_autocheckpoint(writer_.store().handle(), autocheckpoint_pages_);
}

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
  // The caller waits: it writes next (a run's results) or closes, so the whole log is copied
  // now, beside what it writes, rather than on its own thread at the close.
  job.whole_log = wait;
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
  close_log_copier();
}

// The writer thread: the jobs in order; after a failure it discards the rest (the writer
// abandoned the records since the last checkpoint) and the engine's thread throws.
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
    bool committed = false;
    if (work) {
      try {
        writer_.write_records(job.records);
        if (job.write) job.write(writer_.store());
        if (job.checkpoint) writer_.commit_checkpoint(job.engine_state, job.progress, job.status);
        committed = true;  // every job commits: its records, its write or its checkpoint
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
    // After the job is done: a drain returns, and the caller may write, while the log is copied.
    if (committed) copy_log(job.whole_log);
  }
}

}  // namespace spinshear::schema
