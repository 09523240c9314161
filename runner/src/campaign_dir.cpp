#include "spinshear/runner/campaign_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include "spinshear/runner/run_row.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int error) {
  return std::strerror(error);
}

constexpr const char* kReadme =
    "This folder holds the runs of a spinshear campaign (`spinshear run CAMPAIGN.toml`).\n"
    "\n"
    "  campaign.toml            copy of the campaign file last run into this folder\n"
    "  campaign.sqlite          every complete run, merged into one database (`spinshear merge`)\n"
    "  runs/<id>/run.sqlite     one run's store; <id> is the hash of its parameters\n"
    "  runs/<id>/spec.txt       the parameters <id> is the hash of (RunSpec::canonical)\n"
    "  runs/<id>/lock           locked while a process runs the run\n"
    "  runs/<id>/log.txt        what every session of the run printed\n"
    "  runs/<id>/failed.txt     why the last attempt failed, when it did\n"
    "  runs/<id>/pruned.txt     its store was merged into the database it names and removed\n"
    "  slurm/<n>/               one Slurm submission: scripts, task output, job ids\n"
    "\n"
    "`spinshear status <this folder>` lists every run's state and why it is pending;\n"
    "`spinshear run CAMPAIGN.toml` again runs what is missing and repeats nothing.\n"
    "See docs/slurm.md and docs/campaigns.md of spinshear.\n";

}  // namespace

fs::path default_dir(const fs::path& campaign_file) {
  fs::path dir = campaign_file;
  dir.replace_extension(".runs");
  return dir;
}

CampaignDir::CampaignDir(fs::path root) : root_(std::move(root)) {}

void CampaignDir::create() const {
  std::error_code ec;
  if (fs::exists(root_, ec) && !fs::is_directory(root_, ec))
    throw TargetError(root_.string() +
                      " exists and is not a folder: a campaign folder is a folder of its own "
                      "(choose another with --dir)");
  fs::create_directories(runs(), ec);
  if (ec)
    throw RunnerError("cannot create the campaign folder " + runs().string() + ": " + ec.message() +
                      " (choose another folder with --dir)");
  const fs::path readme = root_ / "README.txt";
  if (!fs::exists(readme)) write_file_atomically(readme, kReadme);
}

void CampaignDir::prepare_run(const PlannedRun& run) const {
  const std::string id = run.id();
  std::error_code ec;
  fs::create_directories(run_dir(id), ec);
  if (ec)
    throw RunnerError("cannot create the run folder " + run_dir(id).string() + ": " + ec.message());
  const std::string canonical = run.canonical();
  const fs::path spec = spec_file(id);
  if (!fs::exists(spec) || read_file(spec) != canonical) write_file_atomically(spec, canonical);
}

void CampaignDir::remember_campaign(const fs::path& campaign_file) const {
  const std::string text = read_file(campaign_file);
  const fs::path copy = campaign_copy();
  std::error_code ec;
  if (fs::equivalent(campaign_file, copy, ec)) return;
  if (fs::exists(copy) && read_file(copy) == text) return;
  write_file_atomically(copy, text);
}

std::vector<std::string> CampaignDir::run_ids() const {
  std::vector<std::string> ids;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(runs(), ec))
    if (entry.is_directory()) ids.push_back(entry.path().filename().string());
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::optional<fs::path> CampaignDir::pruned_database(const std::string& id) const {
  std::error_code ec;
  if (!fs::exists(pruned_file(id), ec)) return std::nullopt;
  const std::string text = read_file(pruned_file(id));
  if (!text.starts_with("database ")) return std::nullopt;
  const fs::path named(text.substr(9, text.find('\n') - 9));
  // A database inside the folder is named relative to it, so the folder can move (rsync from
  // the cluster); an absolute name that is gone (a folder pruned before, then moved) is looked
  // for under the same file name in the folder.
  if (named.is_relative()) return root_ / named;
  if (!fs::exists(named, ec) && fs::exists(root_ / named.filename(), ec))
    return root_ / named.filename();
  return named;
}

std::string CampaignDir::database_name(const fs::path& database) const {
  const fs::path inside = fs::absolute(database).lexically_normal().lexically_relative(
      fs::absolute(root_).lexically_normal());
  if (!inside.empty() && *inside.begin() != "..") return inside.string();
  return fs::absolute(database).lexically_normal().string();
}

std::vector<fs::path> CampaignDir::run_stores() const {
  if (!fs::is_directory(runs()))
    throw RunnerError(root_.string() +
                      " is not a campaign folder (it has no runs/ folder; `spinshear run "
                      "CAMPAIGN.toml --dir " +
                      root_.string() + "` makes one)");
  std::vector<fs::path> stores, databases;
  std::error_code ec;
  for (const std::string& id : run_ids()) {
    if (fs::exists(store(id), ec)) {
      stores.push_back(store(id));
    } else if (const std::optional<fs::path> database = pruned_database(id)) {
      if (std::find(databases.begin(), databases.end(), *database) == databases.end())
        databases.push_back(*database);
    }
  }
  // After the stores: a run that has its store is read from it, not from the database.
  stores.insert(stores.end(), databases.begin(), databases.end());
  return stores;
}

Target resolve_target(const fs::path& dir_or_file, const fs::path& dir_option) {
  std::error_code ec;
  if (fs::is_directory(dir_or_file, ec)) {
    if (!dir_option.empty())
      throw TargetError("give a campaign folder or --dir, not both (" + dir_or_file.string() +
                        ", --dir " + dir_option.string() + ")");
    CampaignDir dir(dir_or_file);
    std::optional<fs::path> file;
    if (fs::exists(dir.campaign_copy())) file = dir.campaign_copy();
    return {dir, file};
  }
  if (fs::is_regular_file(dir_or_file, ec))
    return {CampaignDir(dir_option.empty() ? default_dir(dir_or_file) : dir_option), dir_or_file};
  throw TargetError(dir_or_file.string() +
                    " does not exist: give a campaign file (CAMPAIGN.toml) or its folder "
                    "(by default CAMPAIGN.runs beside the file)");
}

// ---------------------------------------------------------------------------------------------
// RunLock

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
  throw RunnerError("cannot lock " + file.string() + ": " + errno_text(error));
}

RunLock RunLock::acquire(const fs::path& file) {
  const int fd = open_lock_file(file);
  struct flock lock = whole_file(F_WRLCK);
  while (::fcntl(fd, F_OFD_SETLKW, &lock) != 0) {
    if (errno == EINTR) continue;
    const int error = errno;
    ::close(fd);
    throw RunnerError("cannot lock " + file.string() + ": " + errno_text(error));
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

// ---------------------------------------------------------------------------------------------
// Run states

const char* to_string(RunState state) {
  switch (state) {
    case RunState::never_started:
      return "pending";
    case RunState::interrupted:
      return "pending";
    case RunState::running:
      return "running";
    case RunState::failed:
      return "failed";
    case RunState::grows:
      return "pending";
    case RunState::complete:
      return "done";
  }
  return "?";
}

std::string RunStatus::reason() const {
  switch (state) {
    case RunState::never_started:
      return window.empty() ? "never started" : window;
    case RunState::interrupted:
      if (checkpoint)
        return "interrupted at step " + std::to_string(steps) + " of " +
               std::to_string(total_steps) + "; resumes from its checkpoint";
      return "interrupted before its first checkpoint; starts over";
    case RunState::running:
      return "running: " + holder + (target.empty() ? "" : "; target " + target);
    case RunState::grows:
      return "complete but " + window + "; grows from its final state";
    case RunState::failed:
      return "failed: " + error;
    case RunState::complete:
      return "complete" + (finished_at.empty() ? "" : " " + finished_at) +
             (drift.empty() ? "" : "; window not stationary: " + drift);
  }
  return "";
}

namespace {

// The drift tests σ_+, p and T_t fail in a complete run's window (schema version 7 on).
std::string drift_of(schema::Store& store) {
  if (!store.has_column("summaries", "stationary")) return "";
  schema::Statement s = store.prepare(
      "SELECT observable, drift_z FROM summaries WHERE stationary = 0 AND observable IN "
      "('sigma_plus', 'pressure', 'T_t') ORDER BY observable");
  std::string drift;
  while (s.step())
    drift += fmt::format("{}{} (z = {:.2g})", drift.empty() ? "" : ", ", s.column_text(0),
                         s.column_double(1));
  return drift;
}

RunStatus inspect(const CampaignDir& dir, const std::string& id, std::uint64_t total_steps,
                  const schema::RunSpec* spec) {
  RunStatus status;
  status.id = id;
  status.total_steps = total_steps;
  const fs::path store_path = dir.store(id);
  const std::optional<LockHolder> holder = lock_holder_info(dir.lock_file(id));
  std::string store_error;
  bool have_store = false;
  std::optional<schema::RunStatus> stored_status;
  if (fs::exists(store_path)) {
    try {
      schema::Store store(store_path, {.read_only = true, .create = false});
      schema::Statement s = store.prepare(
          "SELECT status, coalesce(error, ''), steps, sessions, wall_seconds, N, "
          "warmup_steps + measure_steps, coalesce(finished_at, ''), "
          "(SELECT count(*) FROM checkpoints) FROM runs");
      if (s.step()) {
        have_store = true;
        stored_status = schema::parse_run_status(s.column_text(0), store_path, id);
        status.error = s.column_text(1);
        status.steps = static_cast<std::uint64_t>(s.column_int(2));
        status.sessions = static_cast<std::uint64_t>(s.column_int(3));
        status.wall_seconds = s.column_double(4);
        status.particles = static_cast<std::uint64_t>(s.column_int(5));
        if (status.total_steps == 0)
          status.total_steps = static_cast<std::uint64_t>(s.column_int(6));
        status.finished_at = s.column_text(7);
        status.checkpoint = s.column_int(8) > 0;
        // An auto warm-up's window starts where the store says (it moves on as windows drift).
        if (spec != nullptr && spec->auto_warmup.active)
          status.total_steps = static_cast<std::uint64_t>(s.column_int(6));
        if (spec != nullptr && stored_status == schema::RunStatus::complete) {
          s = schema::Statement();
          const WindowVerdict verdict = window_verdict(store, 1, *spec);
          if (!verdict.satisfied) status.window = verdict.reason;
        }
        if (stored_status == schema::RunStatus::complete) status.drift = drift_of(store);
      }
    } catch (const std::exception& e) {
      store_error = e.what();
    }
  }
  // A store removed by `merge --prune`: the run is in the database pruned.txt names.
  if (!fs::exists(store_path) && !holder && fs::exists(dir.pruned_file(id))) {
    const std::string database = dir.pruned_database(id).value_or(fs::path()).string();
    try {
      schema::Store store(database, {.read_only = true, .create = false});
      schema::Statement s = store.prepare(
          "SELECT run, steps, sessions, wall_seconds, N, warmup_steps + measure_steps, "
          "coalesce(finished_at, '') FROM runs WHERE run_id = ? AND status = ?");
      s.bind(1, std::string_view(id)).bind(2, to_string(schema::RunStatus::complete));
      if (s.step()) {
        const std::int64_t run = s.column_int(0);
        const RunStatus empty = status;  // what a run redone from the start shows
        status.steps = static_cast<std::uint64_t>(s.column_int(1));
        status.sessions = static_cast<std::uint64_t>(s.column_int(2));
        status.wall_seconds = s.column_double(3);
        status.particles = static_cast<std::uint64_t>(s.column_int(4));
        if (status.total_steps == 0)
          status.total_steps = static_cast<std::uint64_t>(s.column_int(5));
        status.finished_at = s.column_text(6) + " (store pruned; in " + database + ")";
        s = schema::Statement();
        const WindowVerdict verdict =
            spec ? window_verdict(store, run, *spec) : WindowVerdict{true, false, 0, ""};
        if (verdict.satisfied) {
          status.state = RunState::complete;
          return status;
        }
        status = empty;
        status.window = "its store was pruned after it was merged into " + database + " (" +
                        verdict.reason +
                        "): a pruned run cannot grow, so it is redone from the start";
        return status;
      }
      status.window = database + " no longer holds the pruned run: it is redone from the start";
    } catch (const std::exception& e) {
      status.window = "its store was pruned and its database cannot be read (" +
                      std::string(e.what()) + "): it is redone from the start";
    }
    return status;  // never started: nothing of it is left here
  }
  if (holder) {
    status.state = RunState::running;
    status.holder = holder->description;
    status.target = holder->target;
    if (holder->step && *holder->step > status.steps) {
      status.steps = *holder->step;
      status.live = true;
    }
    return status;
  }
  if (have_store && stored_status == schema::RunStatus::complete) {
    status.state = status.window.empty() ? RunState::complete : RunState::grows;
    status.error.clear();
    return status;
  }
  if (have_store && stored_status == schema::RunStatus::failed) {
    status.state = RunState::failed;
    if (status.error.empty()) status.error = "(no message stored)";
    return status;
  }
  if (fs::exists(dir.failure_file(id))) {
    status.state = RunState::failed;
    status.error = read_file(dir.failure_file(id));
    while (!status.error.empty() && status.error.back() == '\n') status.error.pop_back();
    return status;
  }
  if (!store_error.empty()) {
    status.state = RunState::failed;
    status.error = "its store cannot be read: " + store_error;
    return status;
  }
  status.error.clear();
  status.state = fs::exists(store_path) ? RunState::interrupted : RunState::never_started;
  return status;
}

}  // namespace

RunStatus inspect_run(const CampaignDir& dir, const PlannedRun& run) {
  const std::uint64_t total =
      run.spec.protocol.warmup_steps + (run.spec.target.active() ? run.spec.target.max_measure_steps
                                                                 : run.spec.protocol.measure_steps);
  RunStatus status = inspect(dir, run.id(), total, &run.spec);
  if (status.particles == 0) status.particles = run.particle_count();
  return status;
}

RunStatus inspect_run(const CampaignDir& dir, const std::string& id) {
  return inspect(dir, id, 0, nullptr);
}

std::vector<std::string> adopt_stored_runs(const CampaignDir& dir, Campaign& campaign,
                                           bool retire) {
  std::vector<std::string> notices;
  std::set<std::string> planned;
  for (PlannedRun& run : campaign.runs) {
    const std::string id = run.spec.id(), legacy = run.spec.legacy_id();
    if (!fs::exists(dir.run_dir(id)) && fs::exists(dir.run_dir(legacy))) run.stored_id = legacy;
    planned.insert(run.id());
  }
  // Folders of version 1 that no planned run takes but whose physics one of them has.
  std::map<std::string, const PlannedRun*> by_physics;
  // (An adopted run is served by its folder: another older folder of it is no concern here.)
  for (const PlannedRun& run : campaign.runs)
    if (run.stored_id.empty()) by_physics.emplace(run.spec.canonical(), &run);
  for (const std::string& id : dir.run_ids()) {
    if (planned.contains(id) || !fs::exists(dir.spec_file(id))) continue;
    std::string physics, window;
    std::istringstream lines(read_file(dir.spec_file(id)));
    for (std::string line; std::getline(lines, line);) {
      if (line.starts_with("measure_steps="))
        window = line.substr(14);
      else
        physics += line + "\n";
    }
    if (window.empty()) continue;
    const auto it = by_physics.find(physics);
    if (it == by_physics.end()) continue;
    std::string where = "the old folder is left as it is";
    if (retire && !lock_holder(dir.lock_file(id))) {
      const fs::path moved = dir.root() / "superseded" / id;
      std::error_code ec;
      fs::create_directories(moved.parent_path(), ec);
      fs::rename(dir.run_dir(id), moved, ec);
      where = ec ? "the old folder could not be moved: " + ec.message()
                 : "the old folder is moved to " + moved.string();
    }
    notices.push_back("run folder " + dir.run_dir(id).string() + " holds run " + it->second->id() +
                      " over " + window +
                      " steps, made by an older spinshear without the final state a run "
                      "grows from: the run is redone from the start over " +
                      std::to_string(it->second->spec.protocol.measure_steps) + " steps (" + where +
                      ")");
  }
  return notices;
}

// ---------------------------------------------------------------------------------------------
// Files and small helpers

int open_campaign_file(const fs::path& file, int flags, mode_t mode) {
  const int fd = ::open(file.c_str(), flags | O_CLOEXEC | O_NOFOLLOW, mode);
  if (fd >= 0) return fd;
  const int error = errno;
  std::error_code ec;
  if (error == ELOOP || fs::is_symlink(file, ec))
    throw RunnerError(file.string() +
                      " is a symbolic link: spinshear writes the files of a campaign folder "
                      "itself and never through a link (it could point at any file); remove "
                      "the link and run again");
  throw RunnerError("cannot open " + file.string() + ": " + errno_text(error));
}

void write_file_atomically(const fs::path& file, const std::string& text) {
  std::string name = ".";
  name.append(file.filename().string()).append(".tmp-XXXXXX");
  std::string temporary = (file.parent_path() / name).string();
  // mkostemp creates a new file (O_EXCL): never a file a link in its place points at.
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0)
    throw RunnerError("cannot write " + file.string() + ": " + errno_text(errno) +
                      " (is the folder writable, the disk full?)");
  int error = 0;
  for (std::size_t done = 0; done < text.size() && error == 0;) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      error = n < 0 ? errno : EIO;
    else
      done += static_cast<std::size_t>(n);
  }
  if (error == 0 && ::fchmod(fd, 0644) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  // rename replaces a link in the file's place, and never writes where it points.
  if (error == 0 && ::rename(temporary.c_str(), file.c_str()) != 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());  // a full disk leaves no temporary file behind
    throw RunnerError("cannot write " + file.string() + ": " + errno_text(error) +
                      (error == ENOSPC || error == EDQUOT || error == EFBIG
                           ? " (the disk or the quota is full: free space and run again)"
                           : " (is the folder writable?)"));
  }
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw RunnerError("cannot read " + file.string() + ": " + errno_text(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::optional<unsigned> control_character(std::string_view text, bool lines) {
  for (std::size_t k = 0; k < text.size(); ++k) {
    const auto byte = static_cast<unsigned char>(text[k]);
    const auto next = k + 1 < text.size() ? static_cast<unsigned char>(text[k + 1]) : 0;
    if (byte == 0xc2 && next >= 0x80 && next <= 0x9f) return next;
    if ((byte < 0x20 && !(lines && (byte == '\n' || byte == '\t'))) || byte == 0x7f) return byte;
  }
  return std::nullopt;
}

std::string printable(std::string_view text) {
  std::string shown;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    const auto byte = static_cast<unsigned char>(c);
    const auto next = k + 1 < text.size() ? static_cast<unsigned char>(text[k + 1]) : 0;
    if (byte == 0xc2 && next >= 0x80 && next <= 0x9f) {
      // U+0080 to U+009F in UTF-8: the C1 controls, which some terminals obey (U+009B is CSI).
      shown += fmt::format("\\u{:04x}", next);
      ++k;
    } else if (c == '\n')
      shown += "\\n";
    else if (c == '\t')
      shown += "\\t";
    else if (c == '\r')
      shown += "\\r";
    else if (byte < 0x20 || byte == 0x7f)
      shown += fmt::format("\\x{:02x}", byte);
    else
      shown += c;
  }
  return shown;
}

std::size_t available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int count = CPU_COUNT(&set);
    if (count > 0) return static_cast<std::size_t>(count);
  }
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  return online > 0 ? static_cast<std::size_t>(online) : 1;
}

}  // namespace spinshear::runner
