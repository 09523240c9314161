#include "spinshear/runner/local_backend.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <functional>
#include <sstream>

#include "spinshear/runner/subprocess.hpp"
#include "spinshear/schema/run_store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

struct Child {
  pid_t pid = -1;
  int fd = -1;
  std::size_t index = 0;
  std::string pending;  // a partial line from the pipe
  std::uint64_t step = 0, first_step = 0, total_steps = 0;
  Clock::time_point started;
  unsigned threads = 1;
  // The child's own speed: its first progress line and its latest.
  bool seen = false;
  std::uint64_t seen_step = 0;
  Clock::time_point seen_at, last_at;
  /// Seconds until the child ends at the speed between its first and latest progress lines;
  /// < 0 while it has none (a second of progress at least).
  double own_remaining_seconds() const {
    const double seconds = std::chrono::duration<double>(last_at - seen_at).count();
    if (!seen || step <= seen_step || seconds < 1.0) return -1;
    return seconds * static_cast<double>(total_steps - std::min(step, total_steps)) /
           static_cast<double>(step - seen_step);
  }
};

// The last non-empty line of a run's log, for a child that died without a stored message.
std::string last_log_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line.rfind("== ", 0) != 0) last = line;
  return last;
}

// "progress STEP TOTAL FIRST" lines of `run-one --machine-progress`.
void parse_lines(Child& child) {
  std::size_t end;
  while ((end = child.pending.find('\n')) != std::string::npos) {
    std::istringstream line(child.pending.substr(0, end));
    child.pending.erase(0, end + 1);
    std::string word;
    line >> word;
    if (word != "progress") continue;
    std::uint64_t step = 0, total = 0, first = 0;
    if (line >> step >> total >> first) {
      child.step = step;
      child.total_steps = total;
      child.first_step = first;
      child.last_at = Clock::now();
      if (!child.seen) {
        child.seen = true;
        child.seen_step = step;
        child.seen_at = child.last_at;
      }
    }
  }
}

// Reads what the child wrote; false at the end of its output.
bool drain(Child& child) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(child.fd, buffer, sizeof buffer);
    if (n > 0) {
      child.pending.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    parse_lines(child);
    return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
  }
}

}  // namespace

double finish_seconds(std::vector<double> running_remaining, const std::vector<double>& queued,
                      std::size_t jobs) {
  // The workers' free times, earliest first (a min-heap).
  std::vector<double> free_at = std::move(running_remaining);
  free_at.resize(std::max(free_at.size(), std::max<std::size_t>(jobs, 1)), 0.0);
  std::make_heap(free_at.begin(), free_at.end(), std::greater<>());
  double finish = *std::max_element(free_at.begin(), free_at.end());
  for (const double seconds : queued) {
    std::pop_heap(free_at.begin(), free_at.end(), std::greater<>());
    free_at.back() += seconds;
    finish = std::max(finish, free_at.back());
    std::push_heap(free_at.begin(), free_at.end(), std::greater<>());
  }
  return finish;
}

double eta_seconds(std::vector<double> running_remaining, const std::vector<double>& queued,
                   std::size_t jobs, double merge_seconds, double scale) {
  return finish_seconds(std::move(running_remaining), queued, jobs) +
         merge_seconds * std::max(scale, 1.0);
}

unsigned run_threads(const PlannedRun& run, std::size_t cores, std::size_t threads_in_use,
                     std::size_t starting_now) {
  const std::size_t free = cores > threads_in_use ? cores - threads_in_use : 0;
  const std::size_t share = free / std::max<std::size_t>(starting_now, 1);
  const engine::NumericalOptions& numerical = run.spec.numerical;
  const std::size_t useful = numerical.useful_threads(run.spec.scene.particle_count());
  return static_cast<unsigned>(
      std::max<std::size_t>(numerical.threads, std::clamp<std::size_t>(share, 1, useful)));
}

LocalReport run_local(const Campaign& campaign, const CampaignDir& dir,
                      const LocalOptions& options) {
  const auto start = Clock::now();
  LocalReport report;
  report.total = campaign.runs.size();
  const std::size_t jobs = options.jobs > 0 ? options.jobs : available_cpus();
  const std::size_t cores = options.cores > 0 ? options.cores : available_cpus();
  const fs::path executable =
      options.executable.empty() ? current_executable() : options.executable;
  const fs::path campaign_file =
      fs::absolute(options.campaign_file.empty() ? fs::path(campaign.file) : options.campaign_file);
  auto emit = [&](LocalEvent::Kind kind, const PlannedRun& run, std::string message = "",
                  std::uint64_t from_step = 0, double seconds = 0, unsigned threads = 1) {
    if (options.on_event)
      options.on_event({kind, &run, std::move(message), from_step, seconds, threads});
  };

  // Work in particle-steps, for the ETA: what is left of every run not complete, and what
  // this call has done so far.
  std::vector<std::uint64_t> committed(campaign.runs.size(), 0);
  std::deque<std::size_t> queue;
  std::vector<std::size_t> waiting;
  for (std::size_t i = 0; i < campaign.runs.size(); ++i) {
    const PlannedRun& run = campaign.runs[i];
    const RunStatus status = inspect_run(dir, run);
    committed[i] = status.steps;
    if (status.state == RunState::complete) {
      ++report.already_complete;
    } else if (status.state == RunState::failed && !options.retry_failed) {
      ++report.skipped_failed;
      report.failures.emplace_back(run.id(), status.error);
    } else if (status.state == RunState::running) {
      waiting.push_back(i);
      emit(LocalEvent::Kind::waiting, run, status.holder);
    } else {
      queue.push_back(i);
    }
  }

  // For the ETA: a run's estimate, and the wall clock against the estimate of the work done in
  // this call (ended children), which scales the estimates of what is left.
  auto estimate = [&options](const PlannedRun& run) {
    return options.estimated_seconds ? options.estimated_seconds(run) : run.particle_steps();
  };
  auto fraction = [](const PlannedRun& run, std::uint64_t from, std::uint64_t to) {
    return run.steps() > 0
               ? static_cast<double>(to - std::min(from, to)) / static_cast<double>(run.steps())
               : 0.0;
  };
  double ended_seconds = 0, ended_estimate = 0;
  std::vector<Child> children;
  bool stopping = false;
  auto last_progress = Clock::now();
  auto last_poll = Clock::now();

  auto spawn_child = [&](std::size_t index) {
    const PlannedRun& run = campaign.runs[index];
    const std::string id = run.id();
    dir.prepare_run(run);
    {
      const std::string line = "== " + schema::utc_now() + " spinshear run (pid " +
                               std::to_string(::getpid()) + ") starts run-one of run " + id + "\n";
      const int log = open_campaign_file(dir.log_file(id), O_WRONLY | O_CREAT | O_APPEND);
      [[maybe_unused]] const auto written = ::write(log, line.data(), line.size());
      ::close(log);
    }
    std::size_t threads_in_use = 0;
    for (const Child& other : children) threads_in_use += other.threads;
    const unsigned threads =
        options.threads_per_run > 0
            ? options.threads_per_run
            : run_threads(run, cores, threads_in_use,
                          std::min(jobs - std::min(jobs, children.size()), queue.size() + 1));
    std::vector<std::string> argv = {executable.string(),
                                     "run-one",
                                     campaign_file.string(),
                                     "--dir",
                                     fs::absolute(dir.root()).string(),
                                     "--run",
                                     id,
                                     "--machine-progress"};
    if (threads != run.spec.numerical.threads) {
      argv.push_back("--threads");
      argv.push_back(std::to_string(threads));
    }
    // Runs that fill the cores leave none for the thread a lone run computes its samples'
    // structure on (engine/src/protocol.cpp): it would only take turns with another run.
    if (jobs * threads >= cores) argv.push_back("--structure-in-line");
    const SpawnedProcess process = spawn_process(argv, dir.log_file(id));
    Child child;
    child.pid = process.pid;
    child.fd = process.stdout_fd;
    child.index = index;
    child.step = child.first_step = committed[index];
    child.total_steps = run.steps();
    child.started = Clock::now();
    child.threads = threads;
    children.push_back(std::move(child));
    emit(LocalEvent::Kind::started, run, "", committed[index], 0, threads);
  };

  auto ended = [&](Child& child, int wait_status) {
    const PlannedRun& run = campaign.runs[child.index];
    const std::string id = run.id();
    const double seconds = seconds_between(child.started, Clock::now());
    const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
    const RunStatus status = inspect_run(dir, run);
    ended_seconds += seconds;
    ended_estimate += estimate(run) * fraction(run, child.first_step, status.steps);
    committed[child.index] = status.steps;
    if (code == 0 && status.state == RunState::complete) {
      ++report.completed;
      emit(LocalEvent::Kind::completed, run, "", child.first_step, seconds);
    } else if (code == kRunOneLocked) {
      waiting.push_back(child.index);
      emit(LocalEvent::Kind::waiting, run,
           status.holder.empty() ? "another process" : status.holder);
    } else if (code == kRunOneInterrupted ||
               (stopping && WIFSIGNALED(wait_status) &&
                (WTERMSIG(wait_status) == SIGTERM || WTERMSIG(wait_status) == SIGINT))) {
      ++report.interrupted;
      emit(LocalEvent::Kind::interrupted, run, status.reason(), child.first_step, seconds);
    } else {
      std::string message;
      if (status.state == RunState::failed) {
        message = status.error;
      } else {
        // The child died without marking its run (a crash, a kill, a usage error): say how,
        // and keep it visible to `status` until the next attempt.
        const std::string last = last_log_line(dir.log_file(id));
        message = "spinshear run-one " + describe_wait_status(wait_status) +
                  (last.empty() ? "" : " after printing: " + last) +
                  " (log: " + dir.log_file(id).string() + ")";
        if (!lock_holder(dir.lock_file(id))) {
          try {
            write_file_atomically(dir.failure_file(id), message + "\n");
          } catch (const RunnerError&) {
          }
        }
      }
      ++report.failed;
      report.failures.emplace_back(id, message);
      emit(LocalEvent::Kind::failed, run, message, child.first_step, seconds);
    }
  };

  auto look_at_waiting = [&] {
    std::vector<std::size_t> still;
    for (const std::size_t index : waiting) {
      const PlannedRun& run = campaign.runs[index];
      const RunStatus status = inspect_run(dir, run);
      committed[index] = status.steps;
      if (status.state == RunState::running) {
        still.push_back(index);
      } else if (status.state == RunState::complete) {
        ++report.completed;
        emit(LocalEvent::Kind::done_elsewhere, run);
      } else if (status.state == RunState::failed) {
        ++report.failed;
        report.failures.emplace_back(run.id(), status.error);
        emit(LocalEvent::Kind::failed_elsewhere, run, status.error);
      } else {
        queue.push_front(index);  // its process ended without finishing: resume it here
      }
    }
    waiting = std::move(still);
  };

  auto progress = [&] {
    LocalProgress p;
    p.total = report.total;
    p.complete = report.already_complete + report.completed;
    p.failed = report.failed;
    p.waiting = waiting.size();
    p.queued = queue.size();
    const auto now = Clock::now();
    p.elapsed_seconds = seconds_between(start, now);
    double observed_seconds = ended_seconds, observed_estimate = ended_estimate;
    for (const Child& child : children) {
      const PlannedRun& run = campaign.runs[child.index];
      const double seconds = seconds_between(child.started, now);
      p.running.push_back({&run, child.step, child.first_step, child.total_steps, seconds});
      // Under a second, a run's clock is mostly its start-up (process, store, placement): it
      // would scale every estimate up many times, so the cost model stands until then.
      if (child.step > child.first_step && seconds >= 1.0) {
        observed_seconds += seconds;
        observed_estimate += estimate(run) * fraction(run, child.first_step, child.step);
      }
    }
    // Seconds per unit of estimate: 1 for the cost model until work is done, then measured.
    double scale = -1;
    if (observed_estimate > 0)
      scale = observed_seconds / observed_estimate;
    else if (options.estimated_seconds)
      scale = 1.0;
    if (scale >= 0) {
      std::vector<double> running, queued;
      for (const Child& child : children) {
        const PlannedRun& run = campaign.runs[child.index];
        // A running run at its own speed once it has one.
        const double own = child.own_remaining_seconds();
        running.push_back(
            own >= 0 ? own : scale * estimate(run) * fraction(run, child.step, run.steps()));
      }
      auto add = [&](std::size_t index) {
        const PlannedRun& run = campaign.runs[index];
        queued.push_back(scale * estimate(run) * fraction(run, committed[index], run.steps()));
      };
      for (const std::size_t index : queue) add(index);
      for (const std::size_t index : waiting) add(index);  // should their holders stop
      p.eta_seconds = eta_seconds(std::move(running), queued, jobs, options.merge_seconds, scale);
      p.eta_merge_seconds = options.merge_seconds * std::max(scale, 1.0);
    }
    if (options.on_progress) options.on_progress(p);
  };

  while (!queue.empty() || !children.empty() || !waiting.empty()) {
    if (!stopping && options.stop_requested && options.stop_requested()) {
      stopping = true;
      report.stopped = true;
      for (const Child& child : children) ::kill(child.pid, SIGTERM);
      report.interrupted += queue.size() + waiting.size();
      queue.clear();
      waiting.clear();
    }
    while (!stopping && children.size() < jobs && !queue.empty()) {
      const std::size_t index = queue.front();
      queue.pop_front();
      const RunStatus status = inspect_run(dir, campaign.runs[index]);
      if (status.state == RunState::running) {  // taken by another process meanwhile
        waiting.push_back(index);
        emit(LocalEvent::Kind::waiting, campaign.runs[index], status.holder);
        continue;
      }
      if (status.state == RunState::complete) {
        ++report.completed;
        emit(LocalEvent::Kind::done_elsewhere, campaign.runs[index]);
        continue;
      }
      committed[index] = status.steps;
      try {
        spawn_child(index);
      } catch (const RunnerError& e) {
        // Its folder cannot take it (a link in place of its log, a full disk): this run fails,
        // the others go on.
        ++report.failed;
        report.failures.emplace_back(campaign.runs[index].id(), e.what());
        emit(LocalEvent::Kind::failed, campaign.runs[index], e.what());
      }
    }

    std::vector<pollfd> fds;
    for (const Child& child : children)
      if (child.fd >= 0) fds.push_back({child.fd, POLLIN, 0});
    const int timeout_ms = 100;
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR)
      throw RunnerError(std::string("poll failed: ") + std::strerror(errno));

    for (auto it = children.begin(); it != children.end();) {
      Child& child = *it;
      if (child.fd >= 0 && !drain(child)) {
        ::close(child.fd);
        child.fd = -1;
      }
      int wait_status = 0;
      const pid_t done = ::waitpid(child.pid, &wait_status, WNOHANG);
      if (done == child.pid) {
        if (child.fd >= 0) {
          drain(child);
          ::close(child.fd);
        }
        ended(child, wait_status);
        it = children.erase(it);
      } else {
        ++it;
      }
    }

    const auto now = Clock::now();
    if (!waiting.empty() && seconds_between(last_poll, now) >= options.poll_seconds) {
      last_poll = now;
      if (!stopping) look_at_waiting();
    }
    if (seconds_between(last_progress, now) >= options.progress_seconds) {
      last_progress = now;
      progress();
    }
  }
  report.seconds = seconds_between(start, Clock::now());
  return report;
}

}  // namespace spinshear::runner
