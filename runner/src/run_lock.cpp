// RunLock (campaign_dir.hpp): the fcntl lock of the open file description on a run's lock
// file, and who holds it, as the holder wrote it into the file.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/schema/run_store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

namespace {

int open_lock_file(const fs::path& file) {
  return open_campaign_file(file, O_RDWR | O_CREAT);
}

struct flock whole_file(short type) {
  struct flock lock {};
  lock.l_type = type;
  lock.l_whence = SEEK_SET;
  lock.l_start = 0;
  lock.l_len = 0;
  lock.l_pid = 0;  // must be 0 for open file description locks
  return lock;
}

}  // namespace

std::optional<RunLock> RunLock::try_acquire(const fs::path& file) {
  const int fd = open_lock_file(file);
  struct flock lock = whole_file(F_WRLCK);
  if (::fcntl(fd, F_OFD_SETLK, &lock) == 0) return RunLock(fd);
  const int error = errno;
  ::close(fd);
  if (error == EACCES || error == EAGAIN) return std::nullopt;
  throw RunnerError("cannot lock " + file.string() + ": " + std::strerror(error));
}

RunLock RunLock::acquire(const fs::path& file) {
  const int fd = open_lock_file(file);
  struct flock lock = whole_file(F_WRLCK);
  while (::fcntl(fd, F_OFD_SETLKW, &lock) != 0) {
    if (errno == EINTR) continue;
    const int error = errno;
    ::close(fd);
    throw RunnerError("cannot lock " + file.string() + ": " + std::strerror(error));
  }
  return RunLock(fd);
}

RunLock::RunLock(RunLock&& other) noexcept : fd_(other.fd_), since_(std::move(other.since_)) {
  other.fd_ = -1;
}

RunLock& RunLock::operator=(RunLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    since_ = std::move(other.since_);
    other.fd_ = -1;
  }
  return *this;
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the only descriptor releases the lock
}

void RunLock::describe_holder(std::optional<std::uint64_t> step, const std::string& target) {
  if (since_.empty()) {
    char host[256] = {};
    const std::string host_name = gethostname(host, sizeof host - 1) == 0 ? host : "unknown";
    since_ =
        "pid " + std::to_string(::getpid()) + " on " + host_name + " since " + schema::utc_now();
  }
  std::string text = since_ + "\n";
  if (step) text += "step " + std::to_string(*step) + "\n";
  if (!target.empty()) text += "target " + target + "\n";
  // Best effort: the lock itself is what matters. Readers may see a torn line and ignore it.
  if (::ftruncate(fd_, 0) != 0) return;
  [[maybe_unused]] const auto written = ::pwrite(fd_, text.data(), text.size(), 0);
}

std::optional<LockHolder> lock_holder_info(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return std::nullopt;
  struct flock lock = whole_file(F_WRLCK);
  const int result = ::fcntl(fd, F_OFD_GETLK, &lock);
  std::optional<LockHolder> holder;
  if (result == 0 && lock.l_type != F_UNLCK) {
    char text[512] = {};
    const auto n = ::pread(fd, text, sizeof text - 1, 0);
    std::istringstream lines(n > 0 ? std::string(text, static_cast<std::size_t>(n)) : "");
    LockHolder h;
    std::getline(lines, h.description);
    for (std::string line; std::getline(lines, line);) {
      unsigned long long step = 0;
      if (std::sscanf(line.c_str(), "step %llu", &step) == 1) h.step = step;
      if (line.starts_with("target ")) h.target = line.substr(7);
    }
    if (h.description.empty()) h.description = "another process";
    holder = std::move(h);
  }
  ::close(fd);
  return holder;
}

std::optional<std::string> lock_holder(const fs::path& file) {
  auto info = lock_holder_info(file);
  if (!info) return std::nullopt;
  return info->description;
}

}  // namespace spinshear::runner
