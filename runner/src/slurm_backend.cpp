#include "spinshear/runner/slurm_backend.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "spinshear/runner/subprocess.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/run_memory.hpp"
#include "spinshear/schema/run_store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

namespace {

std::string job_name(const Campaign& campaign) {
  std::string name = "spinshear-";
  for (char c : campaign.name)
    name +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return name;
}

// A text that goes into a script, on a line of its own: a control character (a line break, a
// carriage return, an escape) would end that line early and start a command, so it is refused.
const std::string& script_text(const std::string& text, const std::string& what) {
  for (const char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw ScriptTextError(what +
                            " holds a control character (a line break, a tab or an "
                            "escape), which a job script cannot hold safely: rename it "
                            "(" +
                            what + ": '" + printable(text) + "')");
  return text;
}

// The value of an #SBATCH line as sbatch reads it (get_argument in sbatch's opt.c): a plain
// word as it is, anything else in double quotes, so that spaces and '#' stay part of it, with '"'
// and '\\' escaped by a backslash.
std::string sbatch_quote(const std::string& text) {
  if (!text.empty() && text.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-./=:,%@+") == std::string::npos)
    return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + "\"";
}

// A folder in an --output file name: '%' is Slurm's replacement symbol, "%%" a literal one. A
// backslash would turn every replacement off (so all tasks would share one file): refused.
std::string output_pattern(const fs::path& folder, const std::string& file) {
  const std::string text = folder.string();
  if (text.find('\\') != std::string::npos)
    throw ScriptTextError("the submission folder " + text +
                          " holds a backslash, which turns off Slurm's --output patterns (every "
                          "task would write one file): choose a campaign folder (--dir) "
                          "without one");
  std::string pattern;
  for (const char c : text) pattern += c == '%' ? std::string("%%") : std::string(1, c);
  return sbatch_quote(pattern + "/" + file);
}

std::string trim(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::size_t start = 0;
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start]))) ++start;
  return text.substr(start);
}

// `sbatch --parsable` prints "JOBID" or "JOBID;CLUSTER".
std::string parsable_job_id(const std::string& out) {
  std::string id = trim(out);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) return "";
  return id;
}

std::string submit(const SlurmOptions& options, const std::vector<std::string>& extra,
                   const fs::path& script, const std::string& what) {
  std::vector<std::string> argv = {options.sbatch, "--parsable"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  argv.push_back(script.string());
  const CommandResult r =
      run_command(argv,
                  "is Slurm's client (sbatch) installed and on PATH? (on this machine: "
                  "scripts/slurm-local.sh start, then the export it prints)");
  const std::string id = parsable_job_id(r.out);
  if (r.exit_code != 0 || id.empty())
    throw RunnerError("sbatch refused the " + what + " (" + shell_command(argv) + ", exit " +
                      std::to_string(r.exit_code) + "): " + trim(r.err + r.out) +
                      "; the script is " + script.string());
  return id;
}

void append_line(const fs::path& file, const std::string& line) {
  const int fd = open_campaign_file(file, O_WRONLY | O_CREAT | O_APPEND);
  const std::string text = line + "\n";
  const auto written = ::write(fd, text.data(), text.size());
  ::close(fd);
  if (written != static_cast<ssize_t>(text.size()))
    throw RunnerError("cannot write " + file.string() + ": " + std::strerror(errno));
}

// Whether an --sbatch-arg sets the option `name` (--time, or its short form -t; --mem and its
// per-CPU and per-GPU forms, which sbatch refuses beside --mem).
bool user_sets(const std::vector<std::string>& args, const std::string& name) {
  for (const std::string& arg : args) {
    const std::string option = arg.substr(0, arg.find_first_of("= "));
    if (name == "--time" && (option == "--time" || arg.rfind("-t", 0) == 0)) return true;
    if (name == "--mem" &&
        (option == "--mem" || option == "--mem-per-cpu" || option == "--mem-per-gpu"))
      return true;
  }
  return false;
}

// Slurm's [D-]HH:MM:SS, rounded up to the minute.
std::string slurm_time(double seconds) {
  const auto minutes = static_cast<unsigned long long>(std::ceil(seconds / 60.0));
  const unsigned long long days = minutes / 1440, hours = minutes % 1440 / 60, rest = minutes % 60;
  const std::string clock = fmt::format("{:02}:{:02}:00", hours, rest);
  return days > 0 ? fmt::format("{}-{}", days, clock) : clock;
}

// The #SBATCH lines of the limits (with a comment that says where they come from), or "" for
// the ones the user gives.
std::string limit_lines(const std::vector<std::string>& args, double seconds, double bytes,
                        const std::string& what) {
  std::ostringstream out;
  if (seconds > 0 && !user_sets(args, "--time")) {
    const double limit = std::max(kSlurmMinimumSeconds, kSlurmTimeMargin * seconds);
    out << "# --time: " << schema::significant(kSlurmTimeMargin, 3) << " x the plan's estimate of "
        << what << " (" << schema::duration_text(seconds) << "), at least "
        << schema::duration_text(kSlurmMinimumSeconds) << "; --sbatch-arg=--time=... replaces it\n"
        << "#SBATCH --time=" << slurm_time(limit) << "\n";
  }
  if (bytes > 0 && !user_sets(args, "--mem")) {
    const double mebibytes = std::ceil(kSlurmMemoryMargin * bytes / (1024.0 * 1024.0));
    out << "# --mem: " << schema::significant(kSlurmMemoryMargin, 3)
        << " x the estimated memory of the largest run (" << schema::memory_text(bytes)
        << "); --sbatch-arg=--mem=... replaces it\n"
        << "#SBATCH --mem=" << static_cast<unsigned long long>(mebibytes) << "M\n";
  }
  return out.str();
}

}  // namespace

fs::path next_submission_folder(const CampaignDir& dir) {
  for (unsigned n = 1;; ++n) {
    const fs::path folder = dir.slurm() / std::to_string(n);
    if (!fs::exists(folder)) return folder;
  }
}

SlurmSubmission slurm_scripts(const Campaign& campaign, const CampaignDir& dir,
                              const std::vector<std::string>& run_ids, const SlurmOptions& options,
                              const fs::path& folder) {
  if (run_ids.empty()) throw RunnerError("no runs to submit");
  SlurmSubmission s;
  s.folder = fs::absolute(folder);
  s.run_ids = run_ids;
  const fs::path executable =
      options.executable.empty() ? current_executable() : options.executable;
  const std::string root = fs::absolute(dir.root()).string();
  // A task gets the cores of its run's engine threads (the campaign's `threads`).
  unsigned threads = 1;
  double bytes = 0;  // the largest run's estimated memory
  for (const PlannedRun& run : campaign.runs)
    if (std::find(run_ids.begin(), run_ids.end(), run.id()) != run_ids.end()) {
      threads = std::max(threads, run.spec.numerical.threads);
      bytes = std::max(bytes, schema::estimate_memory(run.spec).bytes);
    }
  const std::string copy = (s.folder / "campaign.toml").string();
  script_text(campaign.name, "the campaign's name");
  script_text(campaign.file, "the campaign file's path");
  script_text(root, "the campaign folder (--dir)");
  script_text(s.folder.string(), "the submission folder");
  script_text(executable.string(), "the spinshear executable (--spinshear)");
  for (const auto& arg : options.sbatch_args) script_text(arg, "--sbatch-arg");
  for (const auto& id : run_ids) script_text(id, "a run id");
  std::ostringstream a;
  a << "#!/bin/bash\n"
    << "# spinshear campaign '" << campaign.name << "' (" << campaign.file
    << "): " << run_ids.size() << (run_ids.size() == 1 ? " run" : " runs")
    << ", one array task each.\n"
    << "# Written by `spinshear run --backend slurm`. Task K runs the K-th run below with\n"
    << "# `spinshear run-one`, which resumes its run from its checkpoint and does nothing for a\n"
    << "# run that is complete: resubmitting repeats no finished work (docs/slurm.md).\n"
    << "#SBATCH --job-name=" << job_name(campaign) << "\n"
    << "#SBATCH --array=0-" << run_ids.size() - 1;
  if (options.max_parallel > 0) a << "%" << options.max_parallel;
  a << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << threads << "\n"
    << "#SBATCH --output=" << output_pattern(s.folder, "task-%a.out") << "\n"
    << "#SBATCH --open-mode=append\n"
    << limit_lines(options.sbatch_args, options.task_seconds, bytes, "the slowest run");
  for (const auto& arg : options.sbatch_args) a << "#SBATCH " << sbatch_quote(arg) << "\n";
  a << "set -euo pipefail\n"
    << "runs=(\n";
  for (const auto& id : run_ids) a << "  " << shell_quote(id) << "\n";
  a << ")\n"
    << "exec " << shell_command({executable.string(), "run-one", copy, "--dir", root}) << " --run "
    << "\"${runs[$SLURM_ARRAY_TASK_ID]}\"\n";
  s.array_script = a.str();

  std::ostringstream m;
  m << "#!/bin/bash\n"
    << "# Merges every complete run of " << root << " into its campaign.sqlite once the array\n"
    << "# job has ended (submitted with --dependency=afterany:<array job>).\n"
    << "#SBATCH --job-name=" << job_name(campaign) << "-merge\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << output_pattern(s.folder, "merge.out") << "\n"
    << "#SBATCH --open-mode=append\n"
    << limit_lines(options.sbatch_args, options.merge_seconds, 0.0, "the merge");
  for (const auto& arg : options.sbatch_args) m << "#SBATCH " << sbatch_quote(arg) << "\n";
  m << "set -euo pipefail\n"
    << "exec " << shell_command({executable.string(), "merge", root}) << "\n";
  s.merge_script = m.str();
  return s;
}

SlurmSubmission submit_slurm(const Campaign& campaign, const fs::path& campaign_file,
                             const CampaignDir& dir, const std::vector<std::string>& run_ids,
                             const SlurmOptions& options) {
  std::error_code ec;
  // The scripts before any folder: a name they cannot hold leaves nothing behind.
  slurm_scripts(campaign, dir, run_ids, options, next_submission_folder(dir));
  fs::create_directories(dir.slurm(), ec);
  // A new numbered folder: mkdir fails when a concurrent submission took the number.
  fs::path folder;
  for (unsigned n = 1;; ++n) {
    folder = dir.slurm() / std::to_string(n);
    if (fs::create_directory(folder, ec)) break;
    if (ec) throw RunnerError("cannot create " + folder.string() + ": " + ec.message());
  }
  SlurmSubmission s = slurm_scripts(campaign, dir, run_ids, options, folder);
  write_file_atomically(s.folder / "campaign.toml", read_file(campaign_file));
  std::string index;
  for (std::size_t k = 0; k < run_ids.size(); ++k)
    index += std::to_string(k) + " " + run_ids[k] + "\n";
  write_file_atomically(s.folder / "runs.txt", index);
  write_file_atomically(s.folder / "array.sh", s.array_script);
  write_file_atomically(s.folder / "merge.sh", s.merge_script);
  fs::permissions(s.folder / "array.sh", fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add, ec);
  fs::permissions(s.folder / "merge.sh", fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add, ec);

  s.array_job = submit(options, {}, s.folder / "array.sh", "job array");
  write_file_atomically(s.folder / "array_job", s.array_job + "\n");
  if (options.merge_job) {
    s.merge_job = submit(options, {"--dependency=afterany:" + s.array_job}, s.folder / "merge.sh",
                         "merge job");
    write_file_atomically(s.folder / "merge_job", s.merge_job + "\n");
  }
  append_line(dir.slurm() / "submissions.txt", s.folder.filename().string() + " " + s.array_job +
                                                   " " + (s.merge_job.empty() ? "-" : s.merge_job) +
                                                   " " + schema::utc_now());
  return s;
}

namespace {

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::istringstream parts(line);
  for (std::string field; std::getline(parts, field, separator);) fields.push_back(field);
  return fields;
}

// "12_3" -> ("12", "3"); "12" -> ("12", "N/A"), as squeue's %F|%K name a task.
std::pair<std::string, std::string> task_key(const std::string& job_id) {
  const auto underscore = job_id.find('_');
  if (underscore == std::string::npos) return {job_id, "N/A"};
  return {job_id.substr(0, underscore), job_id.substr(underscore + 1)};
}

}  // namespace

std::map<std::pair<std::string, std::string>, JobState> accounting_states(
    const std::string& jobs, std::vector<std::string>& problems) {
  std::map<std::pair<std::string, std::string>, JobState> states;
  CommandResult r;
  try {
    r = run_command({"sacct", "-n", "-P", "-X", "-j", jobs, "-o", "JobID,State,ExitCode"});
  } catch (const RunnerError&) {
    return states;  // no sacct on PATH: squeue alone
  }
  if (r.exit_code != 0) {
    // A cluster without accounting storage says so; anything else is worth a line.
    if (r.err.find("disabled") == std::string::npos &&
        r.err.find("not running a supported accounting_storage") == std::string::npos)
      problems.push_back("sacct -j " + jobs + " failed: " + trim(r.err));
    return states;
  }
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    const std::vector<std::string> fields = split(line, '|');
    if (fields.size() < 3 || fields[0].find('[') != std::string::npos) continue;  // not yet split
    JobState state;
    state.state = fields[1].substr(0, fields[1].find(' '));  // "CANCELLED by 0"
    const std::string code = fields[2].substr(0, fields[2].find(':'));
    state.exit_code = std::atoi(code.c_str());
    if (state.state != "COMPLETED" && fields[2] != "0:0") state.reason = "exit code " + fields[2];
    state.from_accounting = true;
    states[task_key(fields[0])] = state;
  }
  return states;
}

SchedulerView scheduler_view(const CampaignDir& dir) {
  SchedulerView view;
  std::ifstream submissions(dir.slurm() / "submissions.txt");
  if (!submissions) return view;
  // run id -> (array job, index) of its latest submission
  std::map<std::string, std::pair<std::string, std::string>> latest;
  std::vector<std::string> jobs, merge_jobs;
  for (std::string line; std::getline(submissions, line);) {
    std::istringstream words(line);
    std::string folder, array_job, merge_job;
    if (!(words >> folder >> array_job >> merge_job)) continue;
    view.any_submission = true;
    jobs.push_back(array_job);
    if (merge_job != "-") merge_jobs.push_back(merge_job);
    std::ifstream runs(dir.slurm() / folder / "runs.txt");
    std::string index, id;
    while (runs >> index >> id) latest[id] = {array_job, index};
  }
  if (!view.any_submission) return view;
  std::string list;
  for (const auto& job : jobs) list += (list.empty() ? "" : ",") + job;
  for (const auto& job : merge_jobs) list += "," + job;
  // state of (array job, index); index "N/A" for a job that is not an array. The accounting
  // (sacct) remembers the tasks that left the queue; squeue's view of the queue is fresher
  // and names why a task waits.
  std::vector<std::string> accounting_problems;
  std::map<std::pair<std::string, std::string>, JobState> states =
      accounting_states(list, accounting_problems);
  bool queue_failed = false;
  try {
    const CommandResult r =
        run_command({"squeue", "-h", "-r", "-t", "all", "-j", list, "-o", "%F|%K|%T|%r"},
                    "is Slurm's client (squeue) on PATH?");
    if (r.exit_code != 0) {
      queue_failed = true;
      if (states.empty())
        view.problems.push_back(
            "squeue -j " + list + " failed: " + trim(r.err) +
            (r.err.find("Invalid job id") != std::string::npos
                 ? " (Slurm forgets finished jobs after MinJobAge, 300 s by default, and this "
                   "cluster keeps no accounting (sacct); the stores still say how every run "
                   "ended)"
                 : ""));
    } else {
      std::istringstream lines(r.out);
      for (std::string line; std::getline(lines, line);) {
        const std::vector<std::string> fields = split(line, '|');
        if (fields.size() < 4) continue;
        JobState& state = states[{fields[0], fields[1]}];
        state.state = fields[2];
        state.reason = fields[3] == "None" ? "" : fields[3];
        state.from_accounting = false;
      }
    }
  } catch (const RunnerError& e) {
    queue_failed = true;
    view.problems.push_back(e.what());
  }
  for (auto& problem : accounting_problems) view.problems.push_back(std::move(problem));
  std::set<std::string> forgotten;
  for (const auto& [id, task] : latest) {
    SchedulerTask t;
    t.job = task.first + "_" + task.second;
    auto it = states.find(task);
    if (it != states.end()) {
      t.state = it->second.state;
      t.reason = it->second.reason;
    } else {
      t.state = "unknown";
      forgotten.insert(task.first);
    }
    view.tasks[id] = t;
  }
  if (!queue_failed && !forgotten.empty()) {
    std::string text;
    for (const auto& job : forgotten) text += (text.empty() ? "" : ", ") + job;
    view.problems.push_back("the scheduler no longer knows some tasks of job " + text +
                            " (finished more than MinJobAge ago without accounting, or "
                            "cancelled before they started)");
  }
  for (const auto& job : merge_jobs) {
    auto it = states.find({job, "N/A"});
    view.merge_jobs.push_back(job + " " + (it != states.end() ? it->second.state : "unknown"));
  }
  return view;
}

namespace {

bool finished(const std::string& state) {
  static const std::set<std::string> ends = {
      "COMPLETED", "FAILED",    "CANCELLED", "TIMEOUT", "NODE_FAIL",   "OUT_OF_MEMORY",
      "PREEMPTED", "BOOT_FAIL", "DEADLINE",  "REVOKED", "SPECIAL_EXIT"};
  return ends.contains(state);
}

// The state of one job that is not an array from `scontrol show job` (the controller knows
// it until MinJobAge after its end), else from the accounting.
std::optional<JobState> job_state(const std::string& job) {
  const CommandResult r =
      run_command({"scontrol", "-o", "show", "job", job}, "is Slurm's client (scontrol) on PATH?");
  if (r.exit_code == 0) {
    JobState state;
    for (const std::string& word : split(trim(r.out), ' ')) {
      if (word.rfind("JobState=", 0) == 0) state.state = word.substr(9);
      if (word.rfind("Reason=", 0) == 0)
        state.reason = word.substr(7) == "None" ? "" : word.substr(7);
      if (word.rfind("ExitCode=", 0) == 0) state.exit_code = std::atoi(word.substr(9).c_str());
    }
    if (!state.state.empty()) return state;
  }
  std::vector<std::string> problems;
  const auto states = accounting_states(job, problems);
  if (auto it = states.find({job, "N/A"}); it != states.end()) return it->second;
  return std::nullopt;
}

}  // namespace

JobState wait_for_job(const std::string& job, double poll_seconds,
                      const std::function<void(const JobState&)>& on_change) {
  std::string last;
  int unknown = 0;
  for (;;) {
    const std::optional<JobState> state = job_state(job);
    if (!state) {
      // Just submitted jobs are known at once; one the scheduler forgot cannot be waited for.
      if (++unknown >= 3)
        throw RunnerError("the scheduler does not know job " + job +
                          " (neither scontrol nor sacct): cannot wait for it; `spinshear status` "
                          "reads the stores");
    } else {
      unknown = 0;
      if (state->state != last && on_change) on_change(*state);
      last = state->state;
      if (finished(state->state)) return *state;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_seconds));
  }
}

}  // namespace spinshear::runner
