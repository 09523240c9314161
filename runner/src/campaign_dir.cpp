#include "spinshear/runner/campaign_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "spinshear/engine/simulation.hpp"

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

// The files of a campaign folder: opened without following links, written atomically.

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
  return engine::usable_cpus();
}

}  // namespace spinshear::runner
