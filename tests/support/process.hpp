#pragma once
// The one process runner of the test suites: the spinshear binary (SPINSHEAR_BINARY, from
// CMake) as a user runs it, by its arguments or as a shell command line (pipes, other programs
// such as jq, python3 and lmp), stdout and stderr into files, optional limits; and text files.
#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/temp_dir.hpp"

namespace spinshear::test_support {

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

struct ProcessOptions {
  std::string program = SPINSHEAR_BINARY;    ///< what runs (argv[0])
  std::optional<rlim_t> file_size_limit;     ///< RLIMIT_FSIZE in bytes (SIGXFSZ ignored)
  bool drop_privileges = false;              ///< run as nobody (when we are root)
  std::optional<std::string> path_variable;  ///< PATH in the child
  bool own_process_group = false;  ///< a group of its own: kill_group reaches its children
};

struct ProcessResult {
  int exit_code = -1;  ///< -1 when killed by a signal
  int signal = 0;
  std::string out, err;
  std::string all() const { return out + err; }  ///< stdout, then stderr
};

/// PROGRAM ARGUMENTS (spinshear unless options.program says otherwise) started now; stdout and
/// stderr go to files in `folder`.
class Process {
 public:
  Process(const std::vector<std::string>& arguments, const std::filesystem::path& folder,
          const ProcessOptions& options = {})
      : out_(folder / ("out-" + std::to_string(counter()++))), err_(out_.string() + ".err") {
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (options.own_process_group) {
      if (pid_ == 0)
        setpgid(0, 0);
      else
        setpgid(pid_, pid_);  // both sides, so that neither races the other
      group_ = true;
    }
    if (pid_ == 0) {
      const int out = open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(out, 1);
      dup2(err, 2);
      if (options.file_size_limit) {
        ::signal(SIGXFSZ, SIG_IGN);  // a write beyond the limit fails with EFBIG instead
        rlimit limit{*options.file_size_limit, *options.file_size_limit};
        setrlimit(RLIMIT_FSIZE, &limit);
      }
      if (options.drop_privileges && geteuid() == 0) {
        if (setgroups(0, nullptr) != 0 || setgid(65534) != 0 || setuid(65534) != 0) _exit(120);
      }
      if (options.path_variable) setenv("PATH", options.path_variable->c_str(), 1);
      std::string binary = options.program;
      std::vector<std::string> copy = arguments;
      std::vector<char*> argv{binary.data()};
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(binary.c_str(), argv.data());
      _exit(127);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() {
    if (pid_ > 0 && !waited_) {
      kill(group_ ? -pid_ : pid_, SIGKILL);
      wait();
    }
  }
  pid_t pid() const { return pid_; }
  void signal_it(int signal) { kill(pid_, signal); }
  /// The whole process group (needs own_process_group).
  void kill_group(int signal) { kill(-pid_, signal); }
  /// What the process has written to stderr so far.
  std::string err() const { return read_text(err_); }
  ProcessResult wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    waited_ = true;
    ProcessResult r;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    r.out = read_text(out_);
    r.err = read_text(err_);
    return r;
  }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
  bool group_ = false;
  bool waited_ = false;
};

/// Runs spinshear ARGUMENTS to its end.
inline ProcessResult run_spinshear(const std::vector<std::string>& arguments,
                                   const std::filesystem::path& folder,
                                   const ProcessOptions& options = {}) {
  Process p(arguments, folder, options);
  return p.wait();
}

/// Runs the shell command line COMMAND (/bin/sh -c) to its end, its output in files of
/// `folder`.
inline ProcessResult run_shell(const std::string& command, const std::filesystem::path& folder) {
  ProcessOptions options;
  options.program = "/bin/sh";
  return run_spinshear({"-c", command}, folder, options);
}

/// The same in a folder of its own, removed afterwards.
inline ProcessResult run_shell(const std::string& command) {
  const TempDir folder("spinshear-shell");
  return run_shell(command, folder.path());
}

/// Runs `spinshear ARGUMENTS`, the arguments as shell words ("plan 'a file.toml' --json").
inline ProcessResult spinshear(const std::string& arguments, const std::filesystem::path& folder) {
  return run_shell(std::string(SPINSHEAR_BINARY) + " " + arguments, folder);
}
inline ProcessResult spinshear(const std::string& arguments) {
  return run_shell(std::string(SPINSHEAR_BINARY) + " " + arguments);
}

}  // namespace spinshear::test_support
