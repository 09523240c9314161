#include "spinshear/schema/compact_store.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

namespace fs = std::filesystem;

namespace {

// Flushes the copy to disk with the original's permissions, and renames it over the original;
// an errno, or 0.
int replace_with(const fs::path& copy, const fs::path& original) {
  struct stat existing {};
  if (::stat(original.c_str(), &existing) != 0) return errno;
  const int fd = ::open(copy.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  int error = 0;
  if (::fsync(fd) != 0) error = errno;
  if (error == 0 && ::fchmod(fd, existing.st_mode & 07777) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0 && ::rename(copy.c_str(), original.c_str()) != 0) error = errno;
  if (error != 0) return error;
  // The rename is durable once the folder is on disk too (best effort).
  const int folder = ::open(original.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder >= 0) {
    ::fsync(folder);
    ::close(folder);
  }
  return 0;
}

}  // namespace

CompactOutcome compact_run_store(Store& store) {
  const auto start = std::chrono::steady_clock::now();
  if (store.read_only()) return {std::nullopt, "it is open for reading only"};
  if (const std::size_t runs = stored_runs(store).size(); runs != 1)
    return {std::nullopt, "it holds " + std::to_string(runs) + " runs"};
  // Its collision rows fill their pages as they are appended (schema version 12): a copy gains
  // only the free pages, such as those a migration or a discarded window leaves.
  if (store.count("SELECT 1 FROM pragma_freelist_count WHERE freelist_count * 20 >= "
                  "(SELECT page_count FROM pragma_page_count)") == 0)
    return {std::nullopt, ""};
  // Only a store in a rollback journal can be replaced by a file of its own: in WAL mode the
  // -wal and -shm files, found by name, would be shared with the copy. Leaving WAL mode fails
  // while another connection has the store open, which then keeps it as it is.
  sqlite3_busy_timeout(store.handle(), 0);
  std::string mode;
  try {
    Statement journal = store.prepare("PRAGMA journal_mode = DELETE");
    mode = journal.step() ? journal.column_text(0) : "";
  } catch (const StoreError&) {  // SQLITE_BUSY: a reader holds it
  }
  if (mode != "delete") return {std::nullopt, "another connection has it open"};

  std::error_code ec;
  const fs::path original = fs::canonical(store.path(), ec);  // a link's target, not the link
  if (ec) return {std::nullopt, "its path cannot be resolved: " + ec.message()};
  const fs::path copy = original.string() + ".compacting";
  fs::remove(copy, ec);  // left by a compacting that was killed: VACUUM INTO needs a new file
  CompactedStore compacted;
  compacted.bytes_before = fs::file_size(original, ec);
  try {
    store.prepare("VACUUM INTO ?").bind(1, copy.string()).run();
  } catch (const StoreError& e) {
    fs::remove(copy, ec);
    return {std::nullopt, "the compacted copy could not be written: " + e.reason()};
  }
  compacted.bytes_after = fs::file_size(copy, ec);
  if (const int error = replace_with(copy, original); error != 0) {
    fs::remove(copy, ec);
    return {std::nullopt,
            std::string("the compacted copy could not replace it: ") + std::strerror(error)};
  }
  compacted.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {compacted, ""};
}

}  // namespace spinshear::schema
