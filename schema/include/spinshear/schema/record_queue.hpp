#pragma once
// The engine's collision sink when a run writes into its store: the records go in batches
// through a bounded queue to a writer thread that inserts them into the store while the engine
// steps on, so that a one-thread run spends its second core on its store (docs/schema.md,
// "What samples, records, merges and reads cost"). The writer inserts the records into the
// transaction that the next checkpoint commits (RunWriter::write_records), so records and their
// checkpoint still commit together and a killed run resumes from its last checkpoint exactly as
// before; the queue is first in, first out, so the store's rows and their order are those of a
// synchronous writer. After a checkpoint that leaves as many pages in the write-ahead log as
// SQLite's own copy waits for, the thread copies the log into the store file through a second
// connection of its own, so that neither the engine nor the run's connection waits for that
// copy (the one after the last checkpoint goes on while the run writes its results).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "spinshear/schema/run_store.hpp"

namespace spinshear::schema {

class RecordQueue final : public engine::CollisionSink {
 public:
  /// Batches of `batch` records, at most `max_batches` of them waiting (the engine waits for
  /// the writer beyond that: memory stays bounded).
  explicit RecordQueue(RunWriter& writer, std::size_t batch = 4096, std::size_t max_batches = 16);
  ~RecordQueue() override;
  RecordQueue(const RecordQueue&) = delete;
  RecordQueue& operator=(const RecordQueue&) = delete;

  void on_collision(const engine::CollisionRecord& record) override;
  /// record.collision_books: whether the records carry their energy books (before tracking).
  void set_energy_books(bool books) { energy_books_ = books; }
  bool energy_books() const override { return energy_books_; }
  void add(const engine::Sample& sample);
  /// Records handed over since the last checkpoint (the runner checkpoints every 2^18, so that
  /// what a rerun after a kill redoes stays bounded).
  std::size_t records_since_checkpoint() const { return since_checkpoint_; }

  /// Queues the checkpoint `engine_state` after the records before it; with `wait`, returns
  /// when it is committed. Throws the StoreError of a failed write (this one or an earlier one).
  void checkpoint(std::vector<std::uint8_t> engine_state, const Progress& progress,
                  RunStatus status = RunStatus::running, bool wait = false);
  /// A write of the caller's (a snapshot frame) in its place among the records.
  void write(std::function<void(Store&)> job);
  /// Waits until everything queued is written: the store is then the caller's until it queues
  /// again. Records handed over since the last batch stay in `pending()`. Throws the StoreError
  /// of a failed write.
  void drain();
  /// The records not yet queued (after drain: those since the last checkpoint job).
  RecordBuffer& pending() { return current_; }
  /// Ends the writer thread, discarding what is still queued (a failed run's cleanup: the caller
  /// then abandons what the writer wrote since the last checkpoint), and waits for its copy of the
  /// log. Called by the destructor.
  void stop() noexcept;

 private:
  struct Job {
    RecordBuffer records;
    bool checkpoint = false;
    std::vector<std::uint8_t> engine_state;
    Progress progress;
    RunStatus status = RunStatus::running;
    bool whole_log = false;  ///< copy the log after it whatever its size
    std::function<void(Store&)> write;
  };
  void push(Job job);
  void flush_batch();
  void run();
  void open_log_copier();
  /// A passive checkpoint of the log when it holds 1000 pages or more (`whole`: any page).
  void copy_log(bool whole) noexcept;
  void close_log_copier() noexcept;

  RunWriter& writer_;
  bool energy_books_ = true;
  std::size_t batch_, max_batches_;
  RecordBuffer current_;
  std::size_t since_checkpoint_ = 0;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  bool busy_ = false, stopping_ = false;
  std::exception_ptr failure_;
  std::vector<RecordBuffer> spare_;  ///< emptied batches, handed back to keep their memory
  sqlite3* log_copier_ = nullptr;    ///< the thread's own connection, for the log's copy
  int autocheckpoint_pages_ = 0;     ///< the run's connection's, while the thread copies instead
  std::atomic<int> log_pages_{0};    ///< in the log after the last commit (SQLite's WAL hook)
  std::thread thread_;
};

}  // namespace spinshear::schema
