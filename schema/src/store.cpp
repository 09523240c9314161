#include "spinshear/schema/store.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "spinshear/schema/embedded_sql.hpp"
#include "store_text.hpp"

namespace spinshear::schema {

namespace fs = std::filesystem;

StoreError::StoreError(fs::path path, const std::string& reason)
    : std::runtime_error(path.string() + ": " + reason), path_(std::move(path)), reason_(reason) {}

namespace {

std::vector<Migration> embedded_migrations() {
  std::vector<Migration> list;
  for (const auto& file : embedded::kSqlFiles) {
    // NNNN_name.sql: the version is the number before the first underscore.
    const std::string name(file.name);
    if (name.empty() || name[0] < '0' || name[0] > '9') continue;  // not a migration
    const auto underscore = name.find('_');
    int version = 0;
    if (underscore == 0 || underscore == std::string::npos ||
        std::sscanf(name.substr(0, underscore).c_str(), "%d", &version) != 1)
      throw std::logic_error("schema/sql/" + name + " is not named NNNN_name.sql");
    list.push_back({version, name, file.text});
  }
  return list;
}

void check_sequence(const std::vector<Migration>& list) {
  for (std::size_t k = 0; k < list.size(); ++k)
    if (list[k].version != static_cast<int>(k) + 1)
      throw std::logic_error("schema migrations must be numbered 1, 2, 3, ... without gaps: " +
                             list[k].name + " is number " + std::to_string(k + 1));
}

std::string hint(int code, int system_errno) {
  const int primary = code & 0xff;
  if (primary == SQLITE_FULL || system_errno == ENOSPC || system_errno == EDQUOT ||
      system_errno == EFBIG)
    return "; the disk, the quota or the store's size limit is full: free space and run the same "
           "command again (what was committed before is intact)";
  if (code == SQLITE_IOERR_WRITE || code == SQLITE_IOERR_FSYNC || code == SQLITE_IOERR_TRUNCATE ||
      code == SQLITE_IOERR_SHMSIZE)
    return "; writing failed: the disk, the quota or the file-size limit (ulimit -f) is full, or "
           "the "
           "disk is failing: free space and run the same command again (what was committed before "
           "is intact)";
  if (primary == SQLITE_CANTOPEN || primary == SQLITE_READONLY || primary == SQLITE_PERM ||
      system_errno == EACCES || system_errno == EROFS || system_errno == EPERM)
    return "; check that the folder exists and that you may create files in it (SQLite writes "
           "the store and its -wal and -shm files there)";
  if (primary == SQLITE_NOTADB)
    return "; it is not an SQLite database: spinshear leaves it untouched, choose another file";
  if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED)
    return "; another process is writing to it: wait for it to finish or use another file";
  if (primary == SQLITE_CORRUPT)
    return "; the file is damaged: restore it from a copy or delete it";
  if (primary == SQLITE_CONSTRAINT)
    return "; these rows are already stored: is another process writing the same run into this "
           "file?";
  return "";
}

// ---------------------------------------------------------------------------------------------
// The writer's lock: an open-file-description lock on one byte of the store file far beyond
// SQLite's own lock bytes (at 1 GiB), so it neither meets SQLite's locks nor leaves a file of
// its own behind, and it dies with the process. OFD locks carry no pid, and SQLite's unlock
// clears every POSIX lock of the process on the file, so the writer's pid is told by a second
// OFD lock on the byte kWriterPidBase + pid, which F_OFD_GETLK over the range reports.
constexpr off_t kWriterByte = off_t{1} << 62;
constexpr off_t kWriterPidBase = kWriterByte + 4096;
constexpr off_t kPidRange = off_t{1} << 32;

struct flock one_byte(short type, off_t start, off_t length = 1) {
  struct flock lock {};
  lock.l_type = type;
  lock.l_whence = SEEK_SET;
  lock.l_start = start;
  lock.l_len = length;
  lock.l_pid = 0;  // must be 0 for open file description locks
  return lock;
}

// Writers of one process share one lock per file: two Store objects of one process may write
// the same store (SQLite serialises them), and closing a second descriptor of the file would
// drop SQLite's POSIX locks of this process.
struct HeldLock {
  int fd = -1;
  int users = 0;
};
using FileKey = std::pair<std::uint64_t, std::uint64_t>;  // device, inode

std::mutex& held_mutex() {
  static std::mutex m;
  return m;
}
std::map<FileKey, HeldLock>& held_locks() {
  static std::map<FileKey, HeldLock> held;
  return held;
}

std::optional<FileKey> key_of(const fs::path& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return std::nullopt;
  return FileKey{static_cast<std::uint64_t>(info.st_dev), static_cast<std::uint64_t>(info.st_ino)};
}

// "process 1234" from the pid lock beside the writer's lock, or "another process".
std::string writer_of(int fd) {
  struct flock probe = one_byte(F_WRLCK, kWriterPidBase, kPidRange);
  if (::fcntl(fd, F_OFD_GETLK, &probe) == 0 && probe.l_type != F_UNLCK &&
      probe.l_start > kWriterPidBase)
    return "process " + std::to_string(probe.l_start - kWriterPidBase);
  return "another process";
}

// The store's path as an SQLite URI (for immutable=1): reserved characters percent-encoded.
std::string file_uri(const fs::path& path) {
  const std::string absolute = fs::absolute(path).string();
  std::string uri = "file:";
  for (const unsigned char c : absolute) {
    if (c == '%' || c == '?' || c == '#' || c < 0x20 || c >= 0x7f) {
      uri += fmt::format("%{:02X}", c);
    } else {
      uri += static_cast<char>(c);
    }
  }
  return uri + "?immutable=1";
}

fs::path folder_of(const fs::path& path) {
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

}  // namespace

StoreOptions options_for_run_store(const fs::path& path, StoreOptions options) {
  std::error_code error;
  options.remove_if_left_empty = true;
  if (!options.read_only && fs::is_regular_file(path, error) &&
      access(folder_of(path).c_str(), W_OK) != 0) {
    options.read_only = true;
    options.create = false;
  }
  return options;
}

std::optional<std::string> store_writer(const fs::path& path) {
  const std::optional<FileKey> key = key_of(path);
  if (!key) return std::nullopt;
  {
    // Never open (and close) a second descriptor of a file this process writes: see HeldLock.
    const std::lock_guard guard(held_mutex());
    if (held_locks().contains(*key)) return std::nullopt;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct flock probe = one_byte(F_WRLCK, kWriterByte);
  std::optional<std::string> holder;
  if (::fcntl(fd, F_OFD_GETLK, &probe) == 0 && probe.l_type != F_UNLCK) holder = writer_of(fd);
  ::close(fd);
  return holder;
}

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> list = [] {
    auto l = embedded_migrations();
    check_sequence(l);
    return l;
  }();
  return list;
}

int current_schema_version() {
  return migrations().back().version;
}

std::string_view campaign_indexes_sql() {
  for (const auto& file : embedded::kSqlFiles)
    if (file.name == "campaign_indexes.sql") return file.text;
  throw std::logic_error("schema/sql/campaign_indexes.sql is not embedded");
}

// ---------------------------------------------------------------------------------------------
// Store

Store::Store(const fs::path& path, const StoreOptions& options)
    : Store(path, options, migrations()) {}

Store::Store(const fs::path& path, const StoreOptions& options, const std::vector<Migration>& list)
    : path_(path), options_(options) {
  check_sequence(list);
  if (list.empty()) throw std::logic_error("a store needs at least one migration");
  std::error_code error;
  const bool existed = fs::exists(path_, error);
  try {
    open(list);
  } catch (...) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    // A store refused on creation leaves nothing behind. Only while holding the lock: a writer
    // refused by another's lock must not remove the file the other has just created.
    if (!existed && locked_) {
      for (const char* suffix : {"", "-wal", "-shm", "-journal"})
        fs::remove(path_.string() + suffix, error);
    }
    release_lock();
    throw;
  }
}

Store::~Store() {
  const bool remove = created_ && options_.remove_if_left_empty && holds_no_row();
  leave_wal_mode();
  sqlite3_close_v2(db_);
  if (remove) {
    std::error_code error;  // still locked: nobody else opened it meanwhile
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      fs::remove(path_.string() + suffix, error);
  }
  release_lock();
}

bool Store::holds_no_row() noexcept {
  if (db_ == nullptr || options_.read_only) return false;
  try {
    Statement tables(*this, "SELECT name FROM sqlite_schema WHERE type = 'table'");
    while (tables.step())
      if (count("SELECT 1 FROM \"" + tables.column_text(0) + "\" LIMIT 1") > 0) return false;
    return true;
  } catch (const std::exception&) {
    return false;  // when in doubt, keep the file
  }
}

void Store::lock_for_writing() {
  if (const std::optional<FileKey> key = key_of(path_)) {
    const std::lock_guard guard(held_mutex());
    if (auto held = held_locks().find(*key); held != held_locks().end()) {
      ++held->second.users;
      std::tie(device_, inode_) = *key;
      locked_ = true;
      return;
    }
  }
  const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int error = errno;
    throw StoreError(path_, std::string("cannot open it for writing: ") + std::strerror(error) +
                                hint(SQLITE_CANTOPEN, error));
  }
  struct stat info {};
  ::fstat(fd, &info);
  struct flock lock = one_byte(F_WRLCK, kWriterByte);
  if (::fcntl(fd, F_OFD_SETLK, &lock) != 0) {
    const int error = errno;
    const std::string holder = writer_of(fd);
    ::close(fd);
    if (error == EAGAIN || error == EACCES)
      throw StoreLockedError(path_, "the store is being written by " + holder +
                                        ": a store has one writer at a time; wait for it to "
                                        "finish or use another file");
    // A file system without these locks (some network or FUSE mounts): SQLite's own locks
    // still keep its transactions apart.
    if (error == EINVAL || error == ENOLCK || error == ENOSYS || error == EOPNOTSUPP) return;
    throw StoreError(path_, std::string("cannot lock it for writing: ") + std::strerror(error));
  }
  struct flock pid = one_byte(F_RDLCK, kWriterPidBase + ::getpid());
  ::fcntl(fd, F_OFD_SETLK, &pid);  // only names the writer: the lock above is the guard
  const FileKey key{static_cast<std::uint64_t>(info.st_dev),
                    static_cast<std::uint64_t>(info.st_ino)};
  const std::lock_guard guard(held_mutex());
  held_locks()[key] = HeldLock{fd, 1};
  std::tie(device_, inode_) = key;
  locked_ = true;
}

void Store::release_lock() noexcept {
  if (!locked_) return;
  locked_ = false;
  const std::lock_guard guard(held_mutex());
  auto held = held_locks().find({device_, inode_});
  if (held == held_locks().end()) return;
  if (--held->second.users > 0) return;
  ::close(held->second.fd);  // after sqlite3_close: see HeldLock
  held_locks().erase(held);
}

void Store::leave_wal_mode() noexcept {
  // A store closed cleanly goes back to a rollback journal: it then reads from a read-only
  // folder or medium, where WAL would need its -shm file. It fails harmlessly while another
  // connection has the store open (that one leaves WAL when it closes); the next writer
  // switches to WAL again.
  if (db_ == nullptr || options_.read_only || sqlite3_get_autocommit(db_) == 0) return;
  sqlite3_busy_timeout(db_, 0);
  sqlite3_exec(db_, "PRAGMA journal_mode = DELETE", nullptr, nullptr, nullptr);
}

void Store::fail(int code, const std::string& doing) const {
  std::string message = doing + ": ";
  message += db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(code);
  const int system_errno = db_ != nullptr ? sqlite3_system_errno(db_) : 0;
  if (system_errno != 0) message += std::string(" (") + std::strerror(system_errno) + ")";
  message += hint(code, system_errno);
  throw StoreError(path_, message);
}

void Store::execute(std::string_view sql) {
  // sqlite3_exec needs a terminated string.
  const std::string text(sql);
  char* error = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    sqlite3_free(error);
    fail(rc, "cannot run '" + head(sql) + "'");
  }
}

std::int64_t Store::count(std::string_view sql) {
  Statement statement(*this, sql);
  std::int64_t rows = 0;
  while (statement.step()) ++rows;
  return rows;
}

bool Store::has_table(std::string_view table) {
  Statement s(*this, "SELECT 1 FROM sqlite_schema WHERE type IN ('table', 'view') AND name = ?");
  s.bind(1, table);
  return s.step();
}

bool Store::has_column(std::string_view table, std::string_view column) {
  Statement s(*this, "SELECT 1 FROM pragma_table_info(?) WHERE name = ?");
  s.bind(1, table).bind(2, column);
  return s.step();
}

void Store::open(const std::vector<Migration>& list) {
  std::error_code error;
  const bool exists = fs::exists(path_, error);
  if (exists && fs::is_directory(path_, error))
    throw NotAStoreError(path_, "is a folder, not a store file: give the path of a file");
  if (exists && !fs::is_regular_file(path_, error))
    throw NotAStoreError(path_,
                         "is not a regular file (a device, a pipe or a socket): a store is a "
                         "file of its own; give the path of a file");
  const fs::path parent = folder_of(path_);
  if (!exists) {
    if (options_.read_only || !options_.create)
      throw NotAStoreError(path_, "no such store: the file does not exist");
    if (!fs::is_directory(parent, error))
      throw NotAStoreError(path_,
                           "the folder " + parent.string() + " does not exist: create it first");
    created_ = true;
  }

  const bool folder_writable = access(parent.c_str(), W_OK) == 0;
  if (!options_.read_only) {
    // SQLite creates the store's -wal and -shm files beside it: the folder must be writable.
    if (!folder_writable)
      throw StoreError(path_, "cannot write here: the folder " + parent.string() +
                                  " is read-only for this user (a store needs to create its -wal "
                                  "and -shm files beside it): make it writable or choose another "
                                  "folder");
    lock_for_writing();  // before SQLite writes a byte
  }
  // A reader in a folder it cannot write (an archive, a read-only medium) cannot create the
  // -shm file a WAL store needs: nobody can write the store there either, so it is read as
  // immutable. A -wal file left by a writer that did not close holds rows the file lacks.
  const bool immutable = options_.read_only && !folder_writable && !store_writer(path_);
  if (immutable && fs::exists(path_.string() + "-wal", error) &&
      fs::file_size(path_.string() + "-wal", error) > 0)
    throw StoreError(path_,
                     "was not closed cleanly (its -wal file holds rows the store has not "
                     "taken in yet) and its folder " +
                         parent.string() +
                         " is read-only for this user: copy the store with its -wal file to a "
                         "writable folder and open it there once");
  const int flags =
      (options_.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
      SQLITE_OPEN_EXRESCODE | (immutable ? SQLITE_OPEN_URI : 0) |
      SQLITE_OPEN_NOMUTEX;  // one thread per connection: no lock per call
  const int rc =
      sqlite3_open_v2(immutable ? file_uri(path_).c_str() : path_.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) fail(rc, "cannot open");
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, options_.busy_timeout_ms);
  if (!options_.read_only && sqlite3_db_readonly(db_, "main") == 1)
    throw StoreError(path_,
                     "is read-only for this user: give write permission on the file and "
                     "its folder, or use another file");

  // Identify the file before anything could write to it.
  auto pragma = [this](const char* sql) -> std::int64_t {
    sqlite3_stmt* statement = nullptr;
    int code = sqlite3_prepare_v2(db_, sql, -1, &statement, nullptr);
    if (code == SQLITE_OK) code = sqlite3_step(statement);
    if (code != SQLITE_ROW) {
      sqlite3_finalize(statement);
      if ((code & 0xff) == SQLITE_NOTADB)
        throw NotAStoreError(path_,
                             "is not an SQLite database (or it is damaged): spinshear leaves "
                             "it untouched; choose another file");
      fail(code, "cannot read it");
    }
    const std::int64_t value = sqlite3_column_int64(statement, 0);
    sqlite3_finalize(statement);
    return value;
  };
  const auto application_id = pragma("PRAGMA application_id");
  const auto version = pragma("PRAGMA user_version");
  const auto objects = count("SELECT 1 FROM sqlite_schema");
  const int latest = list.back().version;
  if (application_id == kApplicationId) {
    if (version > latest)
      throw NotAStoreError(
          path_, "was written by a newer spinshear (schema version " + std::to_string(version) +
                     "; this build knows versions 1 to " + std::to_string(latest) +
                     "): open it with that newer spinshear; the file is unchanged");
    if (version < 1)
      throw NotAStoreError(path_,
                           "is marked as a spinshear store but has no schema version: it is "
                           "damaged; restore it from a copy or delete it");
  } else if (!(application_id == 0 && version == 0 && objects == 0)) {
    const std::string id = fmt::format("0x{:08x}", static_cast<unsigned>(application_id));
    throw NotAStoreError(path_,
                         std::string("is an SQLite database but not a spinshear store "
                                     "(application_id ") +
                             id + ", " + std::to_string(objects) +
                             " schema objects): spinshear leaves it untouched, choose another "
                             "file");
  }
  version_ = static_cast<int>(version);
  if (options_.read_only) {
    if (version_ == 0) throw NotAStoreError(path_, "is empty: not a spinshear store yet");
    execute("PRAGMA query_only = ON");
    return;
  }

  {
    Statement journal(*this, "PRAGMA journal_mode = WAL");
    const std::string mode = journal.step() ? journal.column_text(0) : "";
    if (mode != "wal")
      throw StoreError(path_, "cannot switch to write-ahead logging (journal mode stays '" + mode +
                                  "'): put the store on a local file system");
  }
  // A 32 MiB page cache holds a commit's pages. Foreign keys stay off (SQLite's default): the
  // writer knows its keys, and checking them costs every collision row a lookup.
  execute("PRAGMA synchronous = NORMAL; PRAGMA cache_size = -32768");
  if (options_.max_page_count > 0)
    execute("PRAGMA max_page_count = " + std::to_string(options_.max_page_count));
  if (version_ < latest) migrate(list, version_);
}

void Store::migrate(const std::vector<Migration>& list, int from) {
  Transaction transaction(*this);
  // Another process may have migrated the file while we waited for the lock.
  Statement reread(*this, "PRAGMA user_version");
  int version = reread.step() ? static_cast<int>(reread.column_int(0)) : from;
  reread = Statement();
  const int file_version = version;  // the file's own, named in the error: nothing is changed
  for (const Migration& migration : list) {
    if (migration.version <= version) continue;
    try {
      execute(migration.sql);
      execute("PRAGMA user_version = " + std::to_string(migration.version));
    } catch (const StoreError& e) {
      throw StoreError(path_, "cannot migrate the store of schema version " +
                                  std::to_string(file_version) + ": the step to version " +
                                  std::to_string(migration.version) + " (" + migration.name +
                                  ") failed, and nothing was changed (the file stays at version " +
                                  std::to_string(file_version) + "): " + e.reason());
    }
    version = migration.version;
  }
  if (from == 0) execute("PRAGMA application_id = " + std::to_string(kApplicationId));
  transaction.commit();
  version_ = version;
}

// ---------------------------------------------------------------------------------------------
// QueryDeadline

namespace {
double monotonic_seconds() {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}
}  // namespace

QueryDeadline::QueryDeadline(Store& store, double seconds)
    : store_(store), deadline_(monotonic_seconds() + seconds) {
  // Every 10^4 virtual-machine instructions: a few microseconds, nothing against a query.
  sqlite3_progress_handler(store_.handle(), 10000, &QueryDeadline::check, this);
}

QueryDeadline::~QueryDeadline() {
  sqlite3_progress_handler(store_.handle(), 0, nullptr, nullptr);
}

int QueryDeadline::check(void* self) {
  auto* deadline = static_cast<QueryDeadline*>(self);
  deadline->passed_ = monotonic_seconds() > deadline->deadline_;
  return deadline->passed_ ? 1 : 0;  // non-zero: SQLite interrupts the statement
}

// ---------------------------------------------------------------------------------------------
// Transaction

Transaction::Transaction(Store& store) : store_(store) {
  // A read-only store reads in one snapshot; a writer takes the write lock up front.
  store_.execute(store_.read_only() ? "BEGIN" : "BEGIN IMMEDIATE");
  open_ = true;
}

Transaction::~Transaction() {
  if (open_ && sqlite3_get_autocommit(store_.handle()) == 0)
    sqlite3_exec(store_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  store_.execute("COMMIT");
  open_ = false;
}

}  // namespace spinshear::schema
