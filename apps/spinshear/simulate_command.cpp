// spinshear simulate: one run of one scene, summary on stdout, progress on stderr.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "spinshear/engine/protocol.hpp"
#include "summary_output.hpp"

namespace spinshear::apps {

namespace {

struct SimulateOptions {
  engine::Scene scene;
  std::optional<double> tau, tau_scaled;
  double warmup_strain = 2.0, measure_strain = 5.0;
  double warmup_time = -1.0, measure_time = -1.0;
  std::uint64_t sample_every = 50;
  std::string friction = "capped";
  bool json = false, quiet = false;
};

// The option a scene key comes from, so errors name what the user typed.
const std::map<std::string, std::string> kOptionOfKey = {
    {"nu", "--nu"}, {"mu", "--mu"}, {"gamma_dot", "--gamma-dot"}, {"tau", "--tau"},
    {"box", "--box"}, {"dt", "--dt"}, {"friction", "--friction"},
    {"warmup", "--warmup-strain/--warmup-time"}, {"measure", "--measure-strain/--measure-time"}};

class ProgressLine {
 public:
  ProgressLine(const engine::Simulation& sim, std::uint64_t total, bool quiet)
      : sim_(sim), total_(total), quiet_(quiet), start_(Clock::now()), first_step_(sim.step_count()) {}
  void operator()(std::uint64_t step) {
    if (quiet_) return;
    const auto now = Clock::now();
    if (step < total_ && now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const double rate = seconds > 0 ? static_cast<double>(step - first_step_) / seconds : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - step) / rate : 0.0;
    std::fprintf(stderr, "step %llu/%llu (%.1f%%), strain %.4g, %.3g steps/s, ETA %.0f s\n",
                 static_cast<unsigned long long>(step), static_cast<unsigned long long>(total_),
                 100.0 * static_cast<double>(step) / static_cast<double>(std::max<std::uint64_t>(total_, 1)),
                 sim_.box().strain(step), rate, eta);
  }

 private:
  using Clock = std::chrono::steady_clock;
  const engine::Simulation& sim_;
  std::uint64_t total_;
  bool quiet_;
  Clock::time_point start_, last_{};
  std::uint64_t first_step_;
};

void run_simulate(SimulateOptions& o) {
  if (o.tau && o.tau_scaled) throw engine::SceneError("tau", "give --tau or --tau-scaled, not both");
  o.scene.friction = engine::friction_rule_from_string(o.friction);
  if (o.tau) o.scene.tau = *o.tau;
  if (o.tau_scaled) o.scene.tau = *o.tau_scaled * o.scene.gamma_dot * o.scene.gamma_dot;
  engine::validate(o.scene);
  if (engine::is_dense(o.scene) && !o.quiet)
    std::cerr << "spinshear: warning: nu = " << o.scene.nu
              << " is above 0.85: preparation is slow and the flow may crystallise or band\n";
  engine::RunProtocol protocol;
  protocol.warmup_steps = engine::steps_for(o.warmup_strain, o.warmup_time, o.scene, "warmup");
  protocol.measure_steps = engine::steps_for(o.measure_strain, o.measure_time, o.scene, "measure");
  if (o.sample_every == 0) throw engine::SceneError("sample_every", "--sample-every must be >= 1");
  protocol.sample_interval = o.sample_every;
  if (protocol.measure_steps < protocol.sample_interval)
    throw engine::SceneError("measure", "the measurement window (" + std::to_string(protocol.measure_steps) +
                                            " steps) must hold at least one sample (--sample-every " +
                                            std::to_string(protocol.sample_interval) + ")");

  const auto start = std::chrono::steady_clock::now();
  engine::Simulation sim(o.scene);
  engine::Measurement measurement(sim);
  ProgressLine progress(sim, protocol.total_steps(), o.quiet);
  engine::RunHooks hooks;
  hooks.on_progress = [&progress](std::uint64_t step) { progress(step); };
  hooks.progress_interval = 1000;
  engine::run_protocol(sim, measurement, protocol, hooks);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  RunFacts facts;
  facts.steps = sim.step_count();
  facts.wall_seconds = seconds;
  facts.particle_steps_per_second =
      seconds > 0 ? static_cast<double>(facts.steps) * static_cast<double>(sim.size()) / seconds : 0.0;
  facts.neighbour_builds = sim.neighbour_list().builds();
  const engine::Summary summary = measurement.summary();
  if (o.json) {
    std::cout << summary_json(o.scene, summary, facts).dump(2) << "\n";
  } else {
    print_summary_table(std::cout, o.scene, summary, facts);
  }
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  options->scene.box = 40.0;
  CLI::App* cmd = app.add_subcommand("simulate", "Run one scene and print its summary");
  auto& s = options->scene;
  cmd->add_option("--nu", s.nu, "area fraction, in (0, 0.9069)")->capture_default_str();
  cmd->add_option("--mu", s.mu, "kinetic friction coefficient, >= 0")->capture_default_str();
  cmd->add_option("--gamma-dot", s.gamma_dot, "shear rate [1/t_col], >= 0")->capture_default_str();
  auto* tau = cmd->add_option("--tau", options->tau, "external torque tau~ [1/t_col^2]");
  auto* tau_scaled = cmd->add_option("--tau-scaled", options->tau_scaled, "external torque tau~/gamma_dot^2");
  tau->excludes(tau_scaled);
  cmd->add_option("--box", s.box, "box side L [a], >= 8")->capture_default_str();
  cmd->add_option("--dt", s.dt, "time step [t_col], in (0, 0.2)")->capture_default_str();
  cmd->add_option("--seed", s.seed, "random seed")->capture_default_str();
  cmd->add_option("--warmup-strain", options->warmup_strain, "warm-up window as a strain")->capture_default_str();
  cmd->add_option("--measure-strain", options->measure_strain, "measurement window as a strain")->capture_default_str();
  cmd->add_option("--warmup-time", options->warmup_time, "warm-up window [t_col] (overrides the strain; needed when gamma_dot = 0)");
  cmd->add_option("--measure-time", options->measure_time, "measurement window [t_col] (overrides the strain)");
  cmd->add_option("--sample-every", options->sample_every, "steps between samples")->capture_default_str();
  cmd->add_option("--friction", options->friction, "friction rule: capped (default) or sign")->capture_default_str();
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
