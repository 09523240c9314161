#pragma once
// A file a command writes for its user (an exported frame, a proposed campaign, a report, a
// table, a plot script): never a store and never one of the command's own inputs, and written
// whole or not at all, through a temporary file beside it that is renamed into place. A store is
// recognised by its bytes (an SQLite header), whatever its name, also through a symbolic link.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace spinshear::schema {

/// A target a command refuses to write (a store, one of its inputs, a folder, a device): a usage
/// error, what() names the option and the file and says what to do. Nothing was written.
class OutputRefused : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Writing the file failed (a full disk, a folder that is not writable): what() names the option
/// and the file. The target is left as it was; no temporary file is left behind.
class OutputFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "a spinshear store" or "an SQLite database" when `file` (followed through links) starts with
/// the SQLite header; nullopt otherwise (also when it does not exist or cannot be read).
std::optional<std::string> database_kind(const std::filesystem::path& file);

/// Refuses (OutputRefused) to write `file` for `option` (e.g. "--out") when it is a store or any
/// SQLite database, the same file (device and inode) as one of `inputs`, a folder, or anything
/// but a regular file (a device such as /dev/null, a pipe). A missing file is fine; its folder
/// must exist. `inputs` may name missing files (they are skipped).
void check_output_file(const std::filesystem::path& file, std::string_view option,
                       const std::vector<std::filesystem::path>& inputs = {});

/// check_output_file, then `write` into a temporary file in the target's folder (the folder of
/// the file a link points to), flushed to disk and renamed over `file`: a reader, or a command
/// that is killed, sees the old content or the new one, never a part. A file that existed keeps
/// its permissions. Throws OutputRefused before anything is written, OutputFailed when writing
/// fails (the temporary file is removed).
void write_output_file(const std::filesystem::path& file, std::string_view option,
                       const std::function<void(std::ostream&)>& write,
                       const std::vector<std::filesystem::path>& inputs = {});
void write_output_file(const std::filesystem::path& file, std::string_view option,
                       std::string_view text,
                       const std::vector<std::filesystem::path>& inputs = {});

}  // namespace spinshear::schema
