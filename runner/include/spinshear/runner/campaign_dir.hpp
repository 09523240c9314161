#pragma once
// The folder of a campaign's runs (docs/slurm.md): one sub-folder per run, named by the run's
// id, with its store, its canonical parameters and the lock of the process running it, so the
// folder explains itself and two runners on one folder never run the same run twice.
//
//   DIR/README.txt                 what the folder is (written once)
//   DIR/campaign.toml              copy of the campaign file last run into DIR (for `status DIR`)
//   DIR/campaign.sqlite            every complete run, merged (`spinshear merge DIR`)
//   DIR/runs/<id>/run.sqlite       the run's store (runner::execute_run)
//   DIR/runs/<id>/spec.txt         RunSpec::canonical(): the parameters the id is the hash of
//   DIR/runs/<id>/lock             locked (fcntl, open file description) while a process runs it
//   DIR/runs/<id>/log.txt          stderr of every session of the run
//   DIR/runs/<id>/failed.txt       why the last attempt failed, when it did
//   DIR/runs/<id>/pruned.txt       the store was merged and removed (`merge --prune`)
//   DIR/slurm/<n>/                 one Slurm submission: scripts, task output, job ids
//   DIR/superseded/<id>/           a run folder of an older spinshear whose run was redone
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/runner/campaign.hpp"

namespace spinshear::runner {

/// A failure of the runner (folders, locks, processes, the scheduler); what() says what went
/// wrong, names the file or command and what to do.
class RunnerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a command was given as a campaign file or folder is neither (it does not exist, or a
/// folder without runs/): a usage error, the command exits 2.
class TargetError : public RunnerError {
 public:
  using RunnerError::RunnerError;
};

/// The default folder of a campaign file: `<file without its extension>.runs` beside it
/// (campaigns/demo.toml -> campaigns/demo.runs). The campaign's name is not used: renaming a
/// campaign must not move (and so rerun) its runs.
std::filesystem::path default_dir(const std::filesystem::path& campaign_file);

class CampaignDir {
 public:
  explicit CampaignDir(std::filesystem::path root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path runs() const { return root_ / "runs"; }
  std::filesystem::path run_dir(const std::string& id) const { return runs() / id; }
  std::filesystem::path store(const std::string& id) const { return run_dir(id) / "run.sqlite"; }
  std::filesystem::path spec_file(const std::string& id) const { return run_dir(id) / "spec.txt"; }
  std::filesystem::path lock_file(const std::string& id) const { return run_dir(id) / "lock"; }
  std::filesystem::path log_file(const std::string& id) const { return run_dir(id) / "log.txt"; }
  std::filesystem::path failure_file(const std::string& id) const {
    return run_dir(id) / "failed.txt";
  }
  /// Left by `merge --prune` in place of the store: the database that holds the run.
  std::filesystem::path pruned_file(const std::string& id) const {
    return run_dir(id) / "pruned.txt";
  }
  std::filesystem::path campaign_db() const { return root_ / "campaign.sqlite"; }
  std::filesystem::path campaign_copy() const { return root_ / "campaign.toml"; }
  std::filesystem::path slurm() const { return root_ / "slurm"; }

  /// Creates DIR and DIR/runs and writes DIR/README.txt when missing. Throws RunnerError
  /// naming the folder when it cannot be created or written.
  void create() const;
  /// Creates DIR/runs/<id> and writes its spec.txt (when missing or different).
  void prepare_run(const PlannedRun& run) const;
  /// Copies the campaign file to DIR/campaign.toml (so `status DIR` knows every run).
  void remember_campaign(const std::filesystem::path& campaign_file) const;
  /// The ids of the run folders present in DIR/runs, sorted.
  std::vector<std::string> run_ids() const;
  /// The database a pruned run's pruned.txt names (nullopt when the run is not pruned).
  std::optional<std::filesystem::path> pruned_database(const std::string& id) const;
  /// How pruned.txt names `database`: relative to DIR when inside it (the folder may move),
  /// otherwise absolute.
  std::string database_name(const std::filesystem::path& database) const;
  /// The stores that hold the campaign's runs, for the readers (tables, fit, report, export):
  /// each run's own store in the order of the run ids, then the databases that the pruned runs'
  /// pruned.txt name (each once). Throws RunnerError when DIR has no runs/ folder.
  std::vector<std::filesystem::path> run_stores() const;

 private:
  std::filesystem::path root_;
};

/// What `status X` and `merge X` mean by X: a campaign file (then the folder is `dir_option`
/// or the file's default folder) or a campaign folder (then the campaign is its campaign.toml
/// copy when there is one). Throws TargetError when X does not exist.
struct Target {
  CampaignDir dir;
  std::optional<std::filesystem::path> campaign_file;
};
Target resolve_target(const std::filesystem::path& dir_or_file,
                      const std::filesystem::path& dir_option = {});

/// An exclusive lock on a file, held until destroyed or until the process ends in any way
/// (SIGKILL included: the kernel releases it). It is an fcntl lock of the open file description
/// (F_OFD_SETLK), so it also excludes other descriptors of the same process and works on NFS.
class RunLock {
 public:
  /// Takes the lock on `file` (created when missing) without waiting; nullopt when another
  /// process (or descriptor) holds it. Throws RunnerError when the file cannot be opened.
  static std::optional<RunLock> try_acquire(const std::filesystem::path& file);
  /// Waits for the lock.
  static RunLock acquire(const std::filesystem::path& file);
  RunLock(RunLock&& other) noexcept;
  RunLock& operator=(RunLock&& other) noexcept;
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  ~RunLock();

  /// Writes "pid <pid> on <host> since <UTC>" into the lock file, for lock_holder(), and the
  /// step the run has reached (a second line "step S"), so that status shows a running run's
  /// progress between its checkpoints.
  /// A targeted run adds a third line "target sigma_plus 0.031/0.02, ..." (progress_text).
  void describe_holder(std::optional<std::uint64_t> step = std::nullopt,
                       const std::string& target = "");

 private:
  explicit RunLock(int fd) : fd_(fd) {}
  int fd_ = -1;
  std::string since_;
};

/// Who holds the lock on `file`, without taking it: the holder's description ("pid 123 on
/// node1 since 2026-01-01T00:00:00Z", or "another process" when it wrote none); nullopt when
/// nobody holds it or the file does not exist.
std::optional<std::string> lock_holder(const std::filesystem::path& file);

struct LockHolder {
  std::string description;            ///< as lock_holder() gives it
  std::optional<std::uint64_t> step;  ///< the step the holder last wrote
  std::string target;                 ///< its errors against the targets, when it wrote them
};
std::optional<LockHolder> lock_holder_info(const std::filesystem::path& file);

/// Stores made before the window left the run's identity (identity version 1) live in folders
/// named by their legacy id: a planned run whose own folder is missing takes the folder of the
/// same run over the same window (PlannedRun::stored_id), which is then complete as it was.
/// Returns a notice for each older folder that holds a planned run over another window: such a
/// store keeps no final state, so the run is redone (in its own folder). With `retire` (`run`
/// does it, `status` does not), such a folder that no process runs is moved to
/// DIR/superseded/<id>, out of the runs that status, merge and run look at (nothing is deleted;
/// merge removes its copy from the database when the redone run is merged).
std::vector<std::string> adopt_stored_runs(const CampaignDir& dir, Campaign& campaign,
                                           bool retire = false);

/// Where a run stands, as its folder tells (store, lock, failure file).
enum class RunState {
  never_started,  ///< no store
  interrupted,    ///< a store that is not complete and nobody runs it: resumes from its checkpoint
  running,        ///< a process holds its lock
  failed,         ///< the last attempt failed (the store says failed, or failed.txt)
  grows,          ///< complete over a shorter window (or a looser target) than asked: grows
  complete,
};
const char* to_string(RunState state);

struct RunStatus {
  std::string id;
  RunState state = RunState::never_started;
  std::uint64_t steps = 0;  ///< committed steps (last checkpoint, or the total when complete);
                            ///< of a running run, the step its process last reported
  bool live = false;        ///< steps is a running process's report, not committed
  std::uint64_t total_steps = 0;  ///< warm-up + window
  std::uint64_t particles = 0;
  std::uint64_t sessions = 0;  ///< processes that worked on the run (store's `sessions`)
  bool checkpoint = false;     ///< the store holds a checkpoint to resume from
  double wall_seconds = 0;     ///< of the committed work of all sessions
  std::string error;           ///< why it failed
  std::string holder;          ///< who runs it
  std::string finished_at;
  std::string window;  ///< a complete run's window against the one asked (window_verdict)
  std::string target;  ///< a running targeted run: its errors against the targets
  /// A complete run whose window is not stationary (physics.md §13): the drifting ones of σ_+,
  /// p and T_t with their z, e.g. "sigma_plus (z = -3.6)"; empty when they pass.
  std::string drift;

  /// Why the run is in its state, in words: "never started", "interrupted at step 4000 of
  /// 11000; resumes from its checkpoint", "failed: ...", "running: pid 12 on host since ...".
  std::string reason() const;
  bool done() const { return state == RunState::complete; }
};

/// Reads the state of one run from DIR (the store is opened read-only; a store that cannot be
/// read counts as failed, with the store's message).
RunStatus inspect_run(const CampaignDir& dir, const PlannedRun& run);
/// The same for a run folder without its campaign (total_steps from the store).
RunStatus inspect_run(const CampaignDir& dir, const std::string& id);

/// Opens a file of a campaign folder (a lock, a log) with `flags` (O_CLOEXEC and O_NOFOLLOW
/// added): a symbolic link in its place is refused with a RunnerError that names it, so that no
/// file a link points at is ever truncated or appended to. Returns the descriptor.
int open_campaign_file(const std::filesystem::path& file, int flags, mode_t mode = 0644);

/// Writes `text` to `file` through a temporary file and a rename, so readers see the old or the
/// new content, never a part; a link in its place is replaced, not followed. Throws RunnerError
/// (and removes the temporary file) when writing fails.
void write_file_atomically(const std::filesystem::path& file, const std::string& text);
std::string read_file(const std::filesystem::path& file);

/// `text` with every control character written out (a line break as \n, an escape as \x1b), so
/// that a name from a file never moves the cursor, recolours or clears the terminal it is printed
/// to, nor starts a line of its own.
std::string printable(std::string_view text);
/// The first control character of `text` as its code point: C0 (below U+0020; a line break and
/// a tab allowed when `lines`), DEL and the C1 controls U+0080–U+009F (in UTF-8); nullopt when
/// it has none. Names and values that reach terminals and job scripts are refused with one.
std::optional<unsigned> control_character(std::string_view text, bool lines = false);

/// Number of CPUs this process may run on (sched_getaffinity), at least 1.
std::size_t available_cpus();

}  // namespace spinshear::runner
