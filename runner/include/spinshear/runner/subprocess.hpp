#pragma once
// Child processes of the runner: `spinshear run-one` children of the local backend, and the
// scheduler's commands (sbatch, squeue) of the Slurm backend.
#include <signal.h>
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace spinshear::runner {

/// The absolute path of the running executable (/proc/self/exe), for starting `run-one`.
std::filesystem::path current_executable();

struct SpawnedProcess {
  pid_t pid = -1;
  int stdout_fd = -1;  ///< read end of a pipe from the child's stdout (non-blocking, close-on-exec)
};

/// Starts `argv` (argv[0] searched on PATH when it has no '/') with stdin from /dev/null, its
/// stdout into a pipe and its stderr appended to `stderr_file` (created when missing). The
/// child stays in the caller's process group, so a signal to the group reaches it too. Throws
/// RunnerError when the process cannot be started.
SpawnedProcess spawn_process(const std::vector<std::string>& argv,
                             const std::filesystem::path& stderr_file);

struct CommandResult {
  int exit_code = -1;  ///< the exit status, or 128 + signal
  std::string out, err;
};

/// Runs `argv` to its end and returns its exit code and output. Throws RunnerError naming the
/// command when it cannot be started (e.g. not installed), with `hint` appended.
CommandResult run_command(const std::vector<std::string>& argv, const std::string& hint = "");

/// "exited with status 3", "was killed by signal 9 (Killed)" from a waitpid status.
std::string describe_wait_status(int status);

/// The words of `argv` quoted for a POSIX shell where needed.
std::string shell_quote(const std::string& word);
std::string shell_command(const std::vector<std::string>& argv);

/// While alive, SIGINT and SIGTERM (Slurm's signal at a time limit or preemption) set a flag
/// instead of ending the process, so a run can save a checkpoint and stop; a second signal of
/// the same kind ends the process at once.
class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  static bool requested();
  static int signal();  ///< the signal that asked, 0 when none

 private:
  struct sigaction previous_int_ {
  }, previous_term_{};
};

}  // namespace spinshear::runner
