#include "spinshear/schema/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ostream>
#include <streambuf>

#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

namespace fs = std::filesystem;

namespace {

std::string quoted(std::string_view option, const fs::path& file) {
  return std::string(option) + " " + file.string();
}

// The first 100 bytes of a regular file (the SQLite header), without blocking on a pipe.
std::optional<std::array<unsigned char, 100>> header_of(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return std::nullopt;
  std::optional<std::array<unsigned char, 100>> header;
  struct stat info {};
  if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode)) {
    std::array<unsigned char, 100> bytes{};
    if (::pread(fd, bytes.data(), bytes.size(), 0) == static_cast<ssize_t>(bytes.size()))
      header = bytes;
  }
  ::close(fd);
  return header;
}

// A stream buffer over a file descriptor that remembers the first failed write's errno.
class DescriptorBuffer : public std::streambuf {
 public:
  explicit DescriptorBuffer(int fd) : fd_(fd) { setp(buffer_.data(), buffer_.data() + size()); }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  static constexpr std::ptrdiff_t size() { return 1 << 16; }
  bool drain() {
    const char* at = pbase();
    while (at < pptr()) {
      const ssize_t n = ::write(fd_, at, static_cast<std::size_t>(pptr() - at));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        if (error_ == 0) error_ = n < 0 ? errno : EIO;
        return false;
      }
      at += n;
    }
    setp(buffer_.data(), buffer_.data() + size());
    return true;
  }
  int fd_;
  int error_ = 0;
  std::array<char, 1 << 16> buffer_{};
};

mode_t new_file_mode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

}  // namespace

std::optional<std::string> database_kind(const fs::path& file) {
  const auto header = header_of(file);
  if (!header || std::memcmp(header->data(), "SQLite format 3", 16) != 0) return std::nullopt;
  // PRAGMA application_id: the big-endian integer at offset 68 of the header.
  const std::uint32_t id = (std::uint32_t{(*header)[68]} << 24) |
                           (std::uint32_t{(*header)[69]} << 16) |
                           (std::uint32_t{(*header)[70]} << 8) | std::uint32_t{(*header)[71]};
  return id == static_cast<std::uint32_t>(kApplicationId) ? "a spinshear store"
                                                          : "an SQLite database";
}

void check_output_file(const fs::path& file, std::string_view option,
                       const std::vector<fs::path>& inputs) {
  const std::string what = quoted(option, file);
  if (file.empty())
    throw OutputRefused(std::string(option) + ": an empty file name: give the file to write");
  struct stat target {};
  if (::stat(file.c_str(), &target) == 0) {
    if (S_ISDIR(target.st_mode))
      throw OutputRefused(what + ": is a folder: give the file to write (e.g. " +
                          (file / "out.txt").string() + ")");
    if (!S_ISREG(target.st_mode))
      throw OutputRefused(what +
                          ": is not a regular file (a device, a pipe or a socket): give a file "
                          "to write");
    if (const auto kind = database_kind(file))
      throw OutputRefused(what + ": is " + *kind +
                          "; spinshear never writes over a database: choose another file");
    for (const auto& input : inputs) {
      struct stat other {};
      if (::stat(input.c_str(), &other) == 0 && other.st_dev == target.st_dev &&
          other.st_ino == target.st_ino)
        throw OutputRefused(what + ": is the same file as the input " + input.string() +
                            ": choose another file to write");
    }
  } else {
    const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
      throw OutputRefused(what + ": the folder " + folder.string() +
                          " does not exist: create it first or choose another file");
  }
  // The journal of a database beside it: writing it would damage the database at its next open.
  const std::string name = file.filename().string();
  for (const std::string_view suffix : {"-wal", "-shm", "-journal"})
    if (name.size() > suffix.size() && name.ends_with(suffix)) {
      fs::path base = file;
      base.replace_filename(name.substr(0, name.size() - suffix.size()));
      if (const auto kind = database_kind(base))
        throw OutputRefused(what + ": belongs to " + *kind + " (" + base.string() +
                            "); choose another file");
    }
}

void write_output_file(const fs::path& file, std::string_view option,
                       const std::function<void(std::ostream&)>& write,
                       const std::vector<fs::path>& inputs) {
  check_output_file(file, option, inputs);
  const std::string what = quoted(option, file);
  // Through a link: the file it points to is replaced, the link stays.
  std::error_code ec;
  fs::path target = fs::weakly_canonical(fs::absolute(file), ec);
  if (ec) target = fs::absolute(file);
  struct stat existing {};
  const mode_t mode =
      ::stat(target.c_str(), &existing) == 0 ? (existing.st_mode & 07777) : new_file_mode();

  std::string name = ".";  // built by appends: GCC 12 misreads "." + a string here
  name.append(target.filename().string()).append(".tmp-XXXXXX");
  std::string temporary = (target.parent_path() / name).string();
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0)
    throw OutputFailed(what + ": cannot create a file in " + target.parent_path().string() + ": " +
                       std::strerror(errno) + " (is the folder writable?)");
  int error = 0;
  try {
    DescriptorBuffer buffer(fd);
    std::ostream out(&buffer);
    write(out);
    out.flush();
    error = buffer.error();
    if (error == 0 && !out) error = EIO;
  } catch (...) {
    ::close(fd);
    ::unlink(temporary.c_str());
    throw;
  }
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (error == 0 && ::fchmod(fd, mode) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0 && ::rename(temporary.c_str(), target.c_str()) != 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());
    throw OutputFailed(what + ": writing failed: " + std::strerror(error) +
                       (error == ENOSPC || error == EDQUOT || error == EFBIG
                            ? " (the disk or the quota is full: free space and run it again)"
                            : "") +
                       "; the file is left as it was");
  }
  // The rename is durable once the folder is on disk too (best effort).
  const int folder = ::open(target.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder >= 0) {
    ::fsync(folder);
    ::close(folder);
  }
}

void write_output_file(const fs::path& file, std::string_view option, std::string_view text,
                       const std::vector<fs::path>& inputs) {
  write_output_file(
      file, option, [text](std::ostream& out) { out << text; }, inputs);
}

}  // namespace spinshear::schema
