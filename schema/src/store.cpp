#include "spinshear/schema/store.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "spinshear/schema/embedded_sql.hpp"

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
    return "; writing failed: the disk, the quota or the file-size limit (ulimit -f) is full, or the "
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
  if (primary == SQLITE_CORRUPT) return "; the file is damaged: restore it from a copy or delete it";
  if (primary == SQLITE_CONSTRAINT)
    return "; these rows are already stored: is another process writing the same run into this "
           "file?";
  return "";
}

std::string head(std::string_view sql) {
  std::string text;
  for (char c : sql) {
    if (text.size() >= 60) return text + "...";
    text += (c == '\n' || c == '\t') ? ' ' : c;
  }
  return text;
}

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> list = [] {
    auto l = embedded_migrations();
    check_sequence(l);
    return l;
  }();
  return list;
}

int current_schema_version() { return migrations().back().version; }

std::string_view campaign_indexes_sql() {
  for (const auto& file : embedded::kSqlFiles)
    if (file.name == "campaign_indexes.sql") return file.text;
  throw std::logic_error("schema/sql/campaign_indexes.sql is not embedded");
}

// ---------------------------------------------------------------------------------------------
// Statement

Statement::Statement(Store& store, std::string_view sql) : store_(&store) {
  const int rc = sqlite3_prepare_v3(store.handle(), sql.data(), static_cast<int>(sql.size()),
                                    SQLITE_PREPARE_PERSISTENT, &statement_, nullptr);
  if (rc != SQLITE_OK) store.fail(rc, "cannot prepare '" + head(sql) + "'");
}

Statement::Statement(Statement&& other) noexcept
    : store_(other.store_), statement_(other.statement_) {
  other.statement_ = nullptr;
}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(statement_);
    store_ = other.store_;
    statement_ = other.statement_;
    other.statement_ = nullptr;
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(statement_); }

Statement& Statement::bind(int index, double value) {
  if (std::isnan(value)) return bind_null(index);
  const int rc = sqlite3_bind_double(statement_, index, value);
  if (rc != SQLITE_OK) store_->fail(rc, "cannot bind parameter " + std::to_string(index));
  return *this;
}

Statement& Statement::bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(statement_, index, value);
  if (rc != SQLITE_OK) store_->fail(rc, "cannot bind parameter " + std::to_string(index));
  return *this;
}

Statement& Statement::bind(int index, std::string_view value) {
  const int rc = sqlite3_bind_text(statement_, index, value.data(), static_cast<int>(value.size()),
                                   SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) store_->fail(rc, "cannot bind parameter " + std::to_string(index));
  return *this;
}

Statement& Statement::bind(int index, std::span<const std::uint8_t> blob) {
  const int rc = sqlite3_bind_blob64(statement_, index, blob.data(), blob.size(), SQLITE_STATIC);
  if (rc != SQLITE_OK) store_->fail(rc, "cannot bind parameter " + std::to_string(index));
  return *this;
}

Statement& Statement::bind_null(int index) {
  const int rc = sqlite3_bind_null(statement_, index);
  if (rc != SQLITE_OK) store_->fail(rc, "cannot bind parameter " + std::to_string(index));
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(statement_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string sql = head(sqlite3_sql(statement_));
  sqlite3_reset(statement_);
  store_->fail(rc, "cannot run '" + sql + "'");
}

void Statement::run() {
  while (step()) {
  }
  sqlite3_reset(statement_);  // the bindings stay: every caller binds all parameters anew
}

void Statement::reset() {
  sqlite3_reset(statement_);
  sqlite3_clear_bindings(statement_);
}

int Statement::columns() const { return sqlite3_column_count(statement_); }
std::string Statement::column_name(int column) const {
  return sqlite3_column_name(statement_, column);
}
bool Statement::is_null(int column) const {
  return sqlite3_column_type(statement_, column) == SQLITE_NULL;
}
double Statement::column_double(int column) const {
  if (is_null(column)) return std::numeric_limits<double>::quiet_NaN();
  return sqlite3_column_double(statement_, column);
}
std::int64_t Statement::column_int(int column) const {
  return sqlite3_column_int64(statement_, column);
}
std::string Statement::column_text(int column) const {
  const auto* text = sqlite3_column_text(statement_, column);
  if (text == nullptr) return {};
  return {reinterpret_cast<const char*>(text),
          static_cast<std::size_t>(sqlite3_column_bytes(statement_, column))};
}
std::vector<std::uint8_t> Statement::column_blob(int column) const {
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(statement_, column));
  const auto size = static_cast<std::size_t>(sqlite3_column_bytes(statement_, column));
  if (data == nullptr) return {};
  return {data, data + size};
}

// ---------------------------------------------------------------------------------------------
// Store

Store::Store(const fs::path& path, const StoreOptions& options)
    : Store(path, options, migrations()) {}

Store::Store(const fs::path& path, const StoreOptions& options,
             const std::vector<Migration>& list)
    : path_(path), options_(options) {
  check_sequence(list);
  if (list.empty()) throw std::logic_error("a store needs at least one migration");
  try {
    open(list);
  } catch (...) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw;
  }
}

Store::~Store() { sqlite3_close_v2(db_); }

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

void Store::open(const std::vector<Migration>& list) {
  std::error_code error;
  const bool exists = fs::exists(path_, error);
  if (exists && fs::is_directory(path_, error))
    throw StoreError(path_, "is a folder, not a store file: give the path of a file");
  if (!exists) {
    if (options_.read_only || !options_.create)
      throw StoreError(path_, "no such store: the file does not exist");
    const fs::path parent = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, error))
      throw StoreError(path_, "the folder " + parent.string() + " does not exist: create it first");
  }

  if (!options_.read_only) {
    // SQLite creates the store's -wal and -shm files beside it: the folder must be writable.
    const fs::path parent = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
    if (access(parent.c_str(), W_OK) != 0)
      throw StoreError(path_, "cannot write here: the folder " + parent.string() +
                                  " is read-only for this user (a store needs to create its -wal "
                                  "and -shm files beside it): make it writable or choose another "
                                  "folder");
  }
  const int flags = (options_.read_only ? SQLITE_OPEN_READONLY
                                        : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
                    SQLITE_OPEN_EXRESCODE |
                    SQLITE_OPEN_NOMUTEX;  // one thread per connection: no lock per call
  const int rc = sqlite3_open_v2(path_.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) fail(rc, "cannot open");
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, options_.busy_timeout_ms);
  if (!options_.read_only && sqlite3_db_readonly(db_, "main") == 1)
    throw StoreError(path_, "is read-only for this user: give write permission on the file and "
                            "its folder, or use another file");

  // Identify the file before anything could write to it.
  auto pragma = [this](const char* sql) -> std::int64_t {
    sqlite3_stmt* statement = nullptr;
    int code = sqlite3_prepare_v2(db_, sql, -1, &statement, nullptr);
    if (code == SQLITE_OK) code = sqlite3_step(statement);
    if (code != SQLITE_ROW) {
      sqlite3_finalize(statement);
      if ((code & 0xff) == SQLITE_NOTADB)
        throw StoreError(path_, "is not an SQLite database (or it is damaged): spinshear leaves "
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
      throw StoreError(path_, "was written by a newer spinshear (schema version " +
                                  std::to_string(version) + "; this build knows versions 1 to " +
                                  std::to_string(latest) +
                                  "): open it with that newer spinshear; the file is unchanged");
    if (version < 1)
      throw StoreError(path_, "is marked as a spinshear store but has no schema version: it is "
                              "damaged; restore it from a copy or delete it");
  } else if (!(application_id == 0 && version == 0 && objects == 0)) {
    char id[16];
    std::snprintf(id, sizeof id, "0x%08x", static_cast<unsigned>(application_id));
    throw StoreError(path_, std::string("is an SQLite database but not a spinshear store "
                                        "(application_id ") +
                                id + ", " + std::to_string(objects) +
                                " schema objects): spinshear leaves it untouched, choose another "
                                "file");
  }
  version_ = static_cast<int>(version);
  if (options_.read_only) {
    if (version_ == 0) throw StoreError(path_, "is empty: not a spinshear store yet");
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
  for (const Migration& migration : list) {
    if (migration.version <= version) continue;
    try {
      execute(migration.sql);
      execute("PRAGMA user_version = " + std::to_string(migration.version));
    } catch (const StoreError& e) {
      throw StoreError(path_, "cannot migrate the store from schema version " +
                                  std::to_string(version) + " to " +
                                  std::to_string(migration.version) + " (" + migration.name +
                                  "), nothing was changed: " + e.reason());
    }
    version = migration.version;
  }
  if (from == 0) execute("PRAGMA application_id = " + std::to_string(kApplicationId));
  transaction.commit();
  version_ = version;
}

// ---------------------------------------------------------------------------------------------
// Transaction

Transaction::Transaction(Store& store) : store_(store) {
  store_.execute("BEGIN IMMEDIATE");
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
