// spinshear simulate: one run of one scene, summary on stdout, progress on stderr; with --db the
// run goes into a store (resumable: rerunning the same command continues a killed run).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <variant>
#include <vector>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/engine/protocol.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/store.hpp"
#include "summary_output.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

// The run's parameters come from the registry (schema/parameters.hpp): one option per
// parameter, typed as text so that the registry parses and checks it exactly as the campaign
// reader does.
struct ParameterOption {
  const schema::Parameter* parameter = nullptr;
  CLI::Option* option = nullptr;
  std::string text;
};

struct SimulateOptions {
  std::vector<std::unique_ptr<ParameterOption>> parameters;
  CLI::Option* record_option = nullptr;
  std::string record;
  std::string db;
  CLI::Option* max_memory_option = nullptr;
  std::string max_memory;
  bool json = false, quiet = false;
};

// The option a registry key comes from, so errors name what the user typed.
std::string option_of(const std::string& key) {
  if (const schema::Parameter* p = schema::find_parameter(key)) return p->option;
  std::string option = "--" + key;
  std::replace(option.begin(), option.end(), '_', '-');
  return option;
}

// The rate and the ETA are measured from the first progress report on (not from the start,
// which includes placing the disks), so the first line has none yet.
class ProgressLine {
 public:
  ProgressLine(double strain_per_step, bool quiet)
      : strain_per_step_(strain_per_step), quiet_(quiet) {}
  void operator()(const runner::RunProgress& p) {
    if (quiet_) return;
    const auto now = Clock::now();
    const bool first = !started_;
    if (first) {
      started_ = true;
      start_ = now;
      start_step_ = p.step;
    } else if (p.step < p.total_steps && now - last_ < std::chrono::seconds(2)) {
      return;
    }
    last_ = now;
    fmt::print(stderr, "step {}/{} ({:.1f}%), strain {:.4g}, ", p.step, p.total_steps,
               100.0 * static_cast<double>(p.step) /
                   static_cast<double>(std::max<std::uint64_t>(p.total_steps, 1)),
               strain_per_step_ * static_cast<double>(p.step));
    const double seconds = std::chrono::duration<double>(now - start_).count();
    if (first || p.step <= start_step_ || !(seconds > 0)) {
      fmt::print(stderr, "rate and ETA from the next line on\n");
      return;
    }
    const double rate = static_cast<double>(p.step - start_step_) / seconds;
    fmt::print(stderr, "{:.3g} steps/s, ETA {:.0f} s\n", rate,
               static_cast<double>(p.total_steps - p.step) / rate);
  }

 private:
  using Clock = std::chrono::steady_clock;
  double strain_per_step_;
  bool quiet_;
  bool started_ = false;
  std::uint64_t start_step_ = 0;
  Clock::time_point start_{}, last_{};
};

// --record's comma-separated list: an item is a record.* parameter of the registry. A flag is
// set by being listed; an item with a value (record.snapshots) takes it from its own option,
// and each of the two needs the other.
struct RecordList {
  std::set<std::string> listed;  // the items with a value that were listed
  bool all = false;
};

RecordList add_record(schema::GivenValues& given, const std::string& list) {
  RecordList record;
  std::vector<std::string> items;
  for (const auto& p : schema::parameters())
    if (p.name.starts_with("record.")) items.push_back(p.name.substr(7));
  // The flags of --record (record.collision_books has an option of its own).
  auto listed = [](const schema::Parameter& p) {
    return p.name.starts_with("record.") && p.type == schema::ParameterType::flag &&
           p.option == "--record";
  };
  for (const auto& p : schema::parameters())
    if (listed(p)) given[p.name] = false;
  std::istringstream text(list);
  for (std::string item; std::getline(text, item, ',');) {
    const schema::Parameter* p = schema::find_parameter("record." + item);
    if (item == "all") {
      record.all = true;
      for (const auto& q : schema::parameters())
        if (listed(q)) given[q.name] = true;
    } else if (p != nullptr && listed(*p)) {
      given[p->name] = true;
    } else if (p != nullptr) {
      record.listed.insert(p->name);
    } else if (item != "none") {
      std::string names;
      for (const auto& name : items) names += name + ", ";
      throw engine::SceneError("record", "unknown record '" + item +
                                             "': give a comma-separated list of " + names +
                                             "or all or none");
    }
  }
  return record;
}

schema::ResolvedRun resolve_options(const SimulateOptions& o) {
  schema::GivenValues given;
  for (const auto& slot : o.parameters)
    if (slot->option->count() > 0)
      given[slot->parameter->name] = schema::parse_value(*slot->parameter, slot->text);
  RecordList record;
  if (o.record_option->count() > 0) record = add_record(given, o.record);
  schema::ResolveOptions options;
  if (o.max_memory_option->count() > 0)
    options.max_memory_bytes = schema::parse_memory_size(o.max_memory);
  schema::ResolvedRun run = schema::resolve(given, options);
  // After the values are checked, so a bad value is named as a campaign names it.
  for (const auto& slot : o.parameters) {
    const schema::Parameter& p = *slot->parameter;
    if (!p.name.starts_with("record.")) continue;
    const std::string item = p.name.substr(7);
    const bool valued = slot->option->count() > 0;
    if (record.listed.contains(p.name) && !valued)
      throw engine::SceneError("record", item + " need " + p.option + " (" + p.allowed() + ")");
    if (valued && !record.listed.contains(p.name) && !record.all)
      throw engine::SceneError("record", p.option + " needs " + item + " in --record");
  }
  return run;
}

// SIGINT / SIGTERM while writing a store: save a checkpoint at the next sample and stop. A
// second signal ends the process at once (the default action is restored by the first).
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void request_stop(int signal) {
  stop_signal = signal;
  std::signal(signal, SIG_DFL);
}

class StopOnSignals {
 public:
  StopOnSignals() {
    stop_signal = 0;
    previous_int_ = std::signal(SIGINT, request_stop);
    previous_term_ = std::signal(SIGTERM, request_stop);
  }
  ~StopOnSignals() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  void (*previous_int_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};

void run_simulate(SimulateOptions& o) {
  const schema::ResolvedRun run = resolve_options(o);
  const schema::RunSpec& spec = run.spec;
  if (engine::is_dense(spec.scene) && !o.quiet)
    std::cerr << "spinshear: warning: nu = " << spec.scene.nu
              << " is above 0.85: preparation is slow and the flow may crystallise or band\n";

  ProgressLine progress(spec.scene.gamma_dot * spec.scene.dt, o.quiet);
  runner::ExecuteOptions options;
  options.on_progress = [&progress](const runner::RunProgress& p) { progress(p); };
  options.on_notice = [quiet = o.quiet](const std::string& text) {
    if (!quiet) std::cerr << "spinshear: " << text << "\n";
  };
  options.checkpoint_every_steps = run.checkpoint_every_steps;
  options.checkpoint_seconds = run.checkpoint_seconds;
  options.stop_requested = [] { return stop_signal != 0; };

  runner::RunResult result;
  if (o.db.empty()) {
    result = runner::simulate(spec, options);
  } else {
    StopOnSignals signals;
    try {
      result = runner::execute_run(spec, o.db, options);
    } catch (const schema::NotAStoreError& e) {
      throw UsageError("--db " + std::string(e.what()));  // names the option and the file
    }
  }
  if (result.outcome == runner::RunOutcome::interrupted)
    throw std::runtime_error("interrupted by a signal at step " + std::to_string(result.steps) +
                             "; the checkpoint is saved in " + o.db +
                             ": run the same command again to continue");

  if (o.json) {
    std::cout << simulate_json(spec, result, o.db).dump(2) << "\n";
  } else {
    const RunFacts facts = run_facts(result);
    print_summary_table(std::cout, spec, result.summary, facts);
    if (spec.auto_warmup.active)
      std::cout << fmt::format(
          "\nwarm-up (auto): strain {:.4g} ({} steps), cap {:.4g}{}\n",
          static_cast<double>(result.warmup_steps) * spec.scene.gamma_dot * spec.scene.dt,
          result.warmup_steps,
          static_cast<double>(spec.auto_warmup.max_warmup_steps) * spec.scene.gamma_dot *
              spec.scene.dt,
          engine::steady_state(result.summary).value_or(true)
              ? ": sigma_plus, pressure and T_t do not drift in the window"
              : ": the cap was reached and the window still drifts");
    if (spec.target.active())
      std::cout << "\ntarget " << schema::target_text(spec.target.relative_error)
                << (result.target_met.value_or(false) ? ": met" : ": not met, the cap was reached")
                << " after a window of " << result.measured_steps << " steps (cap "
                << spec.target.max_measure_steps << "): "
                << schema::progress_text(
                       schema::target_progress(result.summary, spec.target.relative_error))
                << "\n";
    if (!o.db.empty()) {
      std::cout << "\nstore " << o.db << ": run " << result.run_id << ", " << result.collisions
                << " collisions, " << result.samples << " samples";
      if (result.outcome == runner::RunOutcome::already_complete)
        std::cout << " (stored earlier; nothing was run)";
      else if (result.resumed_from_step > 0)
        std::cout << " (resumed from step " << result.resumed_from_step << ")";
      std::cout << "\n";
    }
  }
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run one scene and print its summary; with --db, write it into a store (a killed "
      "run resumes when the same command is run again)");
  auto* db = cmd->add_option("--db", options->db,
                             "store FILE (SQLite): write the run into it, or resume it there")
                 ->check(non_empty);
  for (const auto& p : schema::parameters()) {
    if (p.option == "--record") continue;
    auto slot = std::make_unique<ParameterOption>();
    slot->parameter = &p;
    std::string names = p.option;
    for (const auto& alias : p.aliases) names += "," + alias;
    std::string help = p.help + "; " + p.allowed();
    if (!std::holds_alternative<std::monostate>(p.default_value) ||
        (!p.default_text.empty() && p.default_text != "—"))
      help += "; default " + p.default_description();
    slot->option = cmd->add_option(names, slot->text, help);
    slot->option->type_name(p.type == schema::ParameterType::real       ? "NUMBER"
                            : p.type == schema::ParameterType::count    ? "INTEGER"
                            : p.type == schema::ParameterType::interval ? "STEPS|STRAIN"
                            : p.type == schema::ParameterType::path     ? "FILE"
                                                                        : "TEXT");
    if (p.needs_store) slot->option->needs(db);
    options->parameters.push_back(std::move(slot));
  }
  options->record_option =
      cmd->add_option("--record", options->record,
                      "what to compute and store beyond the summary: a comma-separated list of "
                      "collisions, samples, gr (g(r) and g0), snapshots (with --snapshot-every), "
                      "collision_precision and collision_books (with their options), or all or "
                      "none; collisions, samples and snapshots need --db; default gr")
          ->check(non_empty);
  options->max_memory_option =
      cmd->add_option("--max-memory", options->max_memory,
                      "refuse a scene whose estimated memory is beyond SIZE (bytes, or with K, M, "
                      "G, T); default: the machine's memory")
          ->check(non_empty);
  cmd->add_flag("--json", options->json, "print the summary as one JSON object");
  cmd->add_flag("--quiet", options->quiet, "no progress on stderr");
  cmd->callback([options]() {
    try {
      run_simulate(*options);
    } catch (const engine::SceneError& e) {
      throw engine::SceneError(option_of(e.key()), e.what());
    }
  });
}

}  // namespace spinshear::apps
