#pragma once
// The SQLite store (architecture.md, principles): one module opens, creates, migrates, writes
// and reads a spinshear store. Opening checks that the file is a spinshear store of a version
// this build knows, migrates an older one in one transaction and refuses anything else before
// writing a single byte, so a file that is not ours is left exactly as it was.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace spinshear::schema {

/// PRAGMA application_id of every spinshear store ("SPSH").
inline constexpr std::int32_t kApplicationId = 0x53505348;

/// Every failure of a store: the message names the file, says what went wrong and what to do.
class StoreError : public std::runtime_error {
 public:
  /// what() is "<path>: <reason>".
  StoreError(std::filesystem::path path, const std::string& reason);
  const std::filesystem::path& path() const noexcept { return path_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::filesystem::path path_;
  std::string reason_;
};

/// The store is open for writing in another process: a store has one writer at a time.
class StoreLockedError : public StoreError {
 public:
  using StoreError::StoreError;
};

/// The file given is not a store this build can open: a folder, a device, a missing file where
/// one must exist, a file that is not an SQLite database, another program's database, a store of
/// a newer spinshear. A usage error (the command exits 2); the file is left as it was.
class NotAStoreError : public StoreError {
 public:
  using StoreError::StoreError;
};

/// One schema version: the SQL that turns a store of version - 1 into one of `version`.
struct Migration {
  int version = 0;
  std::string name;  ///< e.g. "0001_initial.sql"
  std::string_view sql;
};

/// The migrations embedded at build time from schema/sql/NNNN_name.sql, in version order.
const std::vector<Migration>& migrations();
/// The schema version this build writes: the last migration's version.
int current_schema_version();
/// schema/sql/campaign_indexes.sql: the indexes merge_store builds in a campaign database.
std::string_view campaign_indexes_sql();

struct StoreOptions {
  bool read_only = false;  ///< open for reading only (never creates or migrates)
  bool create = true;      ///< create the file when it does not exist
  /// Size limit in pages of 4096 bytes (PRAGMA max_page_count); 0: none. A write beyond it
  /// fails like a full disk.
  std::uint64_t max_page_count = 0;
  int busy_timeout_ms = 10000;  ///< how long to wait for another writer's lock
  /// Delete the file at close when this object created it and no table holds a row then (a
  /// run refused after its store was created leaves no empty store behind).
  bool remove_if_left_empty = false;
};

/// The options of a run's own store: `options`, read-only when `path` is a store in a folder
/// this user cannot write (an archive: a writer that finds its run complete there only reads
/// it back; any write fails naming the folder), and removed at close when the store was created
/// for a run that was refused before a row was written.
StoreOptions options_for_run_store(const std::filesystem::path& path, StoreOptions options);

/// Who holds the writer's lock of the store at `path` ("process 1234"), or nothing when no
/// other process has it open for writing.
std::optional<std::string> store_writer(const std::filesystem::path& path);

class Store;

/// A prepared statement. Parameters are 1-based like SQLite's; columns 0-based.
class Statement {
 public:
  Statement() = default;
  Statement(Store& store, std::string_view sql);
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  Statement& bind(int index, double value);  ///< NaN is stored as NULL
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, std::span<const std::uint8_t> blob);
  Statement& bind_null(int index);
  /// Steps once: true when a row is ready, false when done. Throws StoreError.
  bool step();
  /// Steps to the end (for statements without rows) and resets (keeping the bindings).
  void run();
  void reset();

  int columns() const;
  std::string column_name(int column) const;
  bool is_null(int column) const;
  double column_double(int column) const;  ///< NULL reads as NaN
  std::int64_t column_int(int column) const;
  std::string column_text(int column) const;
  std::vector<std::uint8_t> column_blob(int column) const;

 private:
  Store* store_ = nullptr;
  sqlite3_stmt* statement_ = nullptr;
};

class Store {
 public:
  /// Opens (or creates) the store at `path` with this build's schema. Opened for writing, the
  /// store is locked against writers of other processes until it closes (StoreLockedError
  /// names the holder); closed cleanly it leaves WAL mode, so that it reads from a read-only
  /// folder, where a reader opens it as immutable.
  explicit Store(const std::filesystem::path& path, const StoreOptions& options = {});
  /// The same with another list of migrations (tests of the migration mechanism).
  Store(const std::filesystem::path& path, const StoreOptions& options,
        const std::vector<Migration>& migrations);
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;
  ~Store();

  const std::filesystem::path& path() const { return path_; }
  int schema_version() const { return version_; }
  bool read_only() const { return options_.read_only; }
  sqlite3* handle() const { return db_; }

  /// Runs one or more SQL statements that return no rows.
  void execute(std::string_view sql);
  Statement prepare(std::string_view sql) { return Statement(*this, sql); }
  /// Number of rows `sql` (a SELECT) returns.
  std::int64_t count(std::string_view sql);
  /// Whether the store has the table `table` (or a view of that name, as `samples` is from
  /// schema version 13 on), or the column `column` in it: a store opened read-only is not
  /// migrated, so a reader asks before it reads what a migration added.
  bool has_table(std::string_view table);
  bool has_column(std::string_view table, std::string_view column);
  /// Throws StoreError for SQLite result `code`, with `doing` ("cannot write collisions") and
  /// a hint for the user (full disk, permissions, locks).
  [[noreturn]] void fail(int code, const std::string& doing) const;

 private:
  void open(const std::vector<Migration>& migrations);
  void migrate(const std::vector<Migration>& migrations, int from);

  void lock_for_writing();
  void release_lock() noexcept;
  void leave_wal_mode() noexcept;
  bool holds_no_row() noexcept;

  std::filesystem::path path_;
  StoreOptions options_;
  sqlite3* db_ = nullptr;
  int version_ = 0;
  bool locked_ = false;   ///< this object holds a share of the process's writer lock
  bool created_ = false;  ///< this object created the file
  std::uint64_t device_ = 0, inode_ = 0;
};

/// Interrupts every statement of `store` once `seconds` have passed from its construction
/// (SQLite's progress handler): a statement still running then fails with a StoreError, and
/// passed() says that the deadline, not the statement, was the cause. A query a user typed (a
/// condition that recurses) ends in an error instead of a hang.
class QueryDeadline {
 public:
  QueryDeadline(Store& store, double seconds);
  ~QueryDeadline();
  QueryDeadline(const QueryDeadline&) = delete;
  QueryDeadline& operator=(const QueryDeadline&) = delete;
  bool passed() const { return passed_; }

 private:
  static int check(void* self);
  Store& store_;
  double deadline_ = 0;  ///< CLOCK_MONOTONIC seconds
  bool passed_ = false;
};

/// BEGIN IMMEDIATE ... COMMIT (BEGIN on a read-only store); rolls back when destroyed uncommitted
/// (an exception).
class Transaction {
 public:
  explicit Transaction(Store& store);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Store& store_;
  bool open_ = false;
};

}  // namespace spinshear::schema
