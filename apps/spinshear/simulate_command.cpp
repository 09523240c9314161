// spinshear simulate: one run of one scene, summary on stdout, progress on stderr; with --db the
// run goes into a store (resumable: rerunning the same command continues a killed run).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "spinshear/engine/protocol.hpp"
#include "spinshear/schema/execute_run.hpp"
#include "spinshear/schema/initial_state.hpp"
#include "summary_output.hpp"

namespace spinshear::apps {

namespace {

struct SimulateOptions {
  engine::Scene scene;
  std::optional<double> tau, tau_scaled;
  double warmup_strain = 2.0, measure_strain = 5.0;
  double warmup_time = -1.0, measure_time = -1.0;
  std::uint64_t sample_every = 50;
  std::uint64_t replica = 0;
  std::string friction = "capped";
  std::string db;
  std::string initial;
  std::string record = "gr";
  std::uint64_t checkpoint_every = 0;
  std::uint64_t snapshot_every = 0;
  double checkpoint_seconds = 600.0;
  bool json = false, quiet = false;
};

// The option a scene key comes from, so errors name what the user typed.
const std::map<std::string, std::string> kOptionOfKey = {
    {"nu", "--nu"}, {"mu", "--mu"}, {"gamma_dot", "--gamma-dot"}, {"tau", "--tau"},
    {"box", "--box"}, {"dt", "--dt"}, {"friction", "--friction"},
    {"warmup", "--warmup-strain/--warmup-time"}, {"measure", "--measure-strain/--measure-time"},
    {"sample_interval", "--sample-every"}, {"record", "--record"}, {"replica", "--replica"},
    {"initial", "--initial"}};

class ProgressLine {
 public:
  ProgressLine(double strain_per_step, bool quiet) : strain_per_step_(strain_per_step), quiet_(quiet) {}
  void operator()(const schema::RunProgress& p) {
    if (quiet_) return;
    const auto now = Clock::now();
    if (!started_) {
      started_ = true;
      start_ = now;
    }
    if (p.step < p.total_steps && now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const double rate = seconds > 0 ? static_cast<double>(p.step - p.first_step) / seconds : 0.0;
    const double eta = rate > 0 ? static_cast<double>(p.total_steps - p.step) / rate : 0.0;
    std::fprintf(stderr, "step %llu/%llu (%.1f%%), strain %.4g, %.3g steps/s, ETA %.0f s\n",
                 static_cast<unsigned long long>(p.step), static_cast<unsigned long long>(p.total_steps),
                 100.0 * static_cast<double>(p.step) /
                     static_cast<double>(std::max<std::uint64_t>(p.total_steps, 1)),
                 strain_per_step_ * static_cast<double>(p.step), rate, eta);
  }

 private:
  using Clock = std::chrono::steady_clock;
  double strain_per_step_;
  bool quiet_;
  bool started_ = false;
  Clock::time_point start_{}, last_{};
};

schema::Recording parse_record(const std::string& list) {
  schema::Recording record;
  record.pair_distribution = false;
  std::istringstream items(list);
  for (std::string item; std::getline(items, item, ',');) {
    if (item == "collisions") {
      record.collisions = true;
    } else if (item == "samples") {
      record.samples = true;
    } else if (item == "gr") {
      record.pair_distribution = true;
    } else if (item == "snapshots") {  // the interval is --snapshot-every
    } else if (item == "all") {
      record = {true, true, true};
    } else if (item != "none") {
      throw engine::SceneError("record", "unknown record '" + item +
                                             "': give a comma-separated list of collisions, "
                                             "samples, gr, snapshots, or all or none");
    }
  }
  return record;
}

schema::RunSpec run_spec(SimulateOptions& o) {
  if (o.tau && o.tau_scaled) throw engine::SceneError("tau", "give --tau or --tau-scaled, not both");
  schema::RunSpec spec;
  o.scene.friction = engine::friction_rule_from_string(o.friction);
  if (o.tau) o.scene.tau = *o.tau;
  if (o.tau_scaled) {
    o.scene.tau = *o.tau_scaled * o.scene.gamma_dot * o.scene.gamma_dot;
    spec.torque_form = schema::TorqueForm::tau_scaled;
  }
  engine::validate(o.scene);
  spec.scene = o.scene;
  if (!o.initial.empty())
    schema::start_from(spec, schema::load_initial_state(o.initial, spec.protocol.overlap_limit));
  spec.replica = o.replica;
  spec.protocol.warmup_steps = engine::steps_for(o.warmup_strain, o.warmup_time, o.scene, "warmup");
  spec.protocol.measure_steps = engine::steps_for(o.measure_strain, o.measure_time, o.scene, "measure");
  spec.protocol.sample_interval = o.sample_every;
  spec.record = parse_record(o.record);
  auto listed = [&o](const char* item) {
    return ("," + o.record + ",").find("," + std::string(item) + ",") != std::string::npos;
  };
  if (listed("snapshots") && o.snapshot_every == 0)
    throw engine::SceneError("record", "snapshots need --snapshot-every STEPS (an integer >= 1)");
  if (o.snapshot_every > 0 && !listed("snapshots") && !listed("all"))
    throw engine::SceneError("record", "--snapshot-every needs snapshots in --record");
  spec.snapshot_every = o.snapshot_every;
  schema::validate(spec);
  return spec;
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
  const schema::RunSpec spec = run_spec(o);
  if (engine::is_dense(spec.scene) && !o.quiet)
    std::cerr << "spinshear: warning: nu = " << spec.scene.nu
              << " is above 0.85: preparation is slow and the flow may crystallise or band\n";

  ProgressLine progress(spec.scene.gamma_dot * spec.scene.dt, o.quiet);
  schema::ExecuteOptions options;
  options.on_progress = [&progress](const schema::RunProgress& p) { progress(p); };
  options.on_notice = [quiet = o.quiet](const std::string& text) {
    if (!quiet) std::cerr << "spinshear: " << text << "\n";
  };
  options.checkpoint_every_steps = o.checkpoint_every;
  options.checkpoint_seconds = o.checkpoint_seconds;
  options.stop_requested = [] { return stop_signal != 0; };

  schema::RunResult result;
  if (o.db.empty()) {
    result = schema::simulate(spec, options);
  } else {
    StopOnSignals signals;
    result = schema::execute_run(spec, o.db, options);
  }
  if (result.outcome == schema::RunOutcome::interrupted)
    throw std::runtime_error("interrupted by a signal at step " + std::to_string(result.steps) +
                             "; the checkpoint is saved in " + o.db +
                             ": run the same command again to continue");

  RunFacts facts;
  facts.steps = result.steps;
  facts.wall_seconds = result.wall_seconds;
  facts.particle_steps_per_second = result.particle_steps_per_second;
  facts.neighbour_builds = result.neighbour_builds;
  if (o.json) {
    nlohmann::json j = summary_json(spec.scene, result.summary, facts);
    j["run_id"] = result.run_id;
    if (!o.db.empty()) {
      j["store"] = o.db;
      j["outcome"] = result.outcome == schema::RunOutcome::completed ? "completed" : "already_complete";
      j["resumed_from_step"] = result.resumed_from_step;
      j["collisions"] = result.collisions;
      j["sample_rows"] = result.samples;
    }
    std::cout << j.dump(2) << "\n";
  } else {
    print_summary_table(std::cout, spec.scene, result.summary, facts);
    if (!o.db.empty()) {
      std::cout << "\nstore " << o.db << ": run " << result.run_id << ", " << result.collisions
                << " collisions, " << result.samples << " samples";
      if (result.outcome == schema::RunOutcome::already_complete)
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
  options->scene.box = 40.0;
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Run one scene and print its summary; with --db, write it into a store (a killed "
                  "run resumes when the same command is run again)");
  auto& s = options->scene;
  auto* nu = cmd->add_option("--nu", s.nu, "area fraction, in (0, 0.9069)")->capture_default_str();
  cmd->add_option("--mu", s.mu, "kinetic friction coefficient, >= 0")->capture_default_str();
  cmd->add_option("--gamma-dot", s.gamma_dot, "shear rate [1/t_col], >= 0")->capture_default_str();
  auto* tau = cmd->add_option("--tau", options->tau, "external torque tau~ [1/t_col^2]");
  auto* tau_scaled = cmd->add_option("--tau-scaled", options->tau_scaled, "external torque tau~/gamma_dot^2");
  tau->excludes(tau_scaled);
  auto* box = cmd->add_option("--box", s.box, "box side L [a], >= 8")->capture_default_str();
  cmd->add_option("--initial", options->initial,
                  "start from this LAMMPS data file of disks (atom_style sphere, diameter 2, "
                  "square box, no tilt; its box and N give --box and --nu); its hash is part of "
                  "the run's identity")
      ->check(CLI::ExistingFile)
      ->excludes(nu)
      ->excludes(box);
  cmd->add_option("--dt", s.dt, "time step [t_col], in (0, 0.2)")->capture_default_str();
  cmd->add_option("--seed", s.seed, "random seed")->capture_default_str();
  cmd->add_option("--replica", options->replica, "replica number (part of the run's identity)")
      ->capture_default_str();
  cmd->add_option("--warmup-strain", options->warmup_strain, "warm-up window as a strain")->capture_default_str();
  cmd->add_option("--measure-strain", options->measure_strain, "measurement window as a strain")->capture_default_str();
  cmd->add_option("--warmup-time", options->warmup_time, "warm-up window [t_col] (overrides the strain; needed when gamma_dot = 0)");
  cmd->add_option("--measure-time", options->measure_time, "measurement window [t_col] (overrides the strain)");
  cmd->add_option("--sample-every", options->sample_every, "steps between samples")->capture_default_str();
  cmd->add_option("--friction", options->friction, "friction rule: capped (default) or sign")->capture_default_str();
  auto* db = cmd->add_option("--db", options->db,
                             "store FILE (SQLite): write the run into it, or resume it there");
  cmd->add_option("--record", options->record,
                  "what to compute and store beyond the summary: a comma-separated list of "
                  "collisions, samples, gr (g(r) and g0), snapshots (with --snapshot-every), or all "
                  "or none; collisions, samples and snapshots need --db")
      ->capture_default_str();
  cmd->add_option("--snapshot-every", options->snapshot_every,
                  "with --record snapshots: a frame of the state every STEPS steps (the final "
                  "state of a run in a store is always kept); spinshear export writes them")
      ->needs(db);
  cmd->add_option("--checkpoint-every", options->checkpoint_every,
                  "checkpoint at least every STEPS steps (0: by wall clock only)")
      ->capture_default_str()
      ->needs(db);
  cmd->add_option("--checkpoint-seconds", options->checkpoint_seconds,
                  "checkpoint at least every SECONDS of wall clock (0: never by wall clock)")
      ->capture_default_str()
      ->needs(db);
  cmd->add_flag("--json", options->json, "print the summary as one JSON object");
  cmd->add_flag("--quiet", options->quiet, "no progress on stderr");
  cmd->callback([options]() {
    try {
      run_simulate(*options);
    } catch (const engine::SceneError& e) {
      auto it = kOptionOfKey.find(e.key());
      throw engine::SceneError(it != kOptionOfKey.end() ? it->second : "--" + e.key(), e.what());
    }
  });
}

}  // namespace spinshear::apps
