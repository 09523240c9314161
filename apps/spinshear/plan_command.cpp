// spinshear plan: reads, validates and expands a campaign file and prints its runs with their
// cost, estimated from the engine's speed measured on this machine. Runs nothing.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "option_checks.hpp"
#include "plan_disk.hpp"
#include "plan_tolerance_output.hpp"
#include "spinshear/planning/collision_rates.hpp"
#include "spinshear/planning/cost.hpp"
#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/subprocess.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/output_file.hpp"
#include "spinshear/schema/parameters.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

struct PlanOptions {
  std::string file;
  std::string max_memory;
  bool json = false;
  bool summary = false;
  double calibration_seconds = 0.5;
  std::optional<double> rate;
  std::string tolerance;             ///< --tolerance: plan to it with the accuracy model
  std::optional<double> confidence;  ///< --confidence: standard errors of the statistical term
  std::string model;
  std::string write;
};

const char* form_name(schema::TorqueForm form) {
  return form == schema::TorqueForm::tau ? "tau" : "tau_scaled";
}

std::string auto_warmup_text(const planning::AutoWarmupBound& b) {
  return fmt::format(
      "{} run(s) with warmup_strain = \"auto\": the plan cannot know their warm-up in advance and "
      "counts each with its first window's warm-up (strain {:g}), as if that window were "
      "stationary; each window that drifts adds its own length, up to max_warmup_strain: at most "
      "{:.3g} particle-steps ({}) more if every one drifted to its cap",
      b.runs, schema::kAutoFirstWarmupStrain, b.extra_particle_steps,
      schema::duration_text(b.extra_seconds));
}

nlohmann::json plan_json(const runner::Campaign& c, const planning::CostModel& cost) {
  nlohmann::json out;
  out["campaign"] = {{"name", c.name}, {"file", c.file},         {"description", c.description},
                     {"seed", c.seed}, {"replicas", c.replicas}, {"grids", c.grids}};
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : c.runs) {
    const auto& s = run.spec.scene;
    const auto& p = run.spec.protocol;
    const double tau_scaled = run.spec.tau_scaled();
    runs.push_back(
        {{"id", run.id()},
         {"grid", run.grid},
         {"replica", run.spec.replica},
         {"seed", s.seed},
         {"nu", s.nu},
         {"nu_realised", s.realised_nu()},
         {"mu", s.mu},
         {"gamma_dot", s.gamma_dot},
         {"tau", s.tau},
         {"tau_scaled", std::isfinite(tau_scaled) ? nlohmann::json(tau_scaled) : nullptr},
         {"torque_form", form_name(run.spec.torque_form)},
         {"box", s.box},
         {"dt", s.dt},
         {"friction", engine::to_string(s.friction)},
         {"particles", run.particle_count()},
         {"warmup_steps", p.warmup_steps},
         {"warmup_auto", run.spec.auto_warmup.active},
         {"max_warmup_steps", run.spec.auto_warmup.active
                                  ? nlohmann::json(run.spec.auto_warmup.max_warmup_steps)
                                  : nlohmann::json(nullptr)},
         {"measure_steps", p.measure_steps},
         {"steps", run.steps()},
         {"sample_interval", p.sample_interval},
         {"gr_interval", p.gr_interval},
         {"overlap_limit", p.overlap_limit},
         {"record",
          {{"collisions", run.spec.record.collisions},
           {"samples", run.spec.record.samples},
           {"gr", run.spec.record.pair_distribution}}},
         {"checkpoint_seconds", run.checkpoint_seconds},
         {"checkpoint_every", run.checkpoint_every_steps},
         {"overrides", run.overrides},
         {"particle_steps", run.particle_steps()},
         {"estimated_seconds", cost.seconds(run)}});
    // Every other parameter the registry stores (restitution, ...), by its JSON key.
    nlohmann::json& j = runs.back();
    for (const schema::Parameter& parameter : schema::parameters()) {
      const std::string& key = parameter.json_key;
      if (key.empty() || !parameter.stored || j.contains(key)) continue;
      const schema::ParameterValue v = parameter.stored(run.spec);
      if (const auto* x = std::get_if<double>(&v))
        j[key] = std::isfinite(*x) ? nlohmann::json(*x) : nlohmann::json(nullptr);
      else if (const auto* n = std::get_if<std::uint64_t>(&v))
        j[key] = *n;
      else if (const auto* b = std::get_if<bool>(&v))
        j[key] = *b;
      else if (const auto* t = std::get_if<std::string>(&v))
        j[key] = *t;
    }
  }
  out["runs"] = std::move(runs);
  nlohmann::json grids = nlohmann::json::array();
  const auto totals = planning::totals_by_grid(c, cost);
  for (const auto& name : c.grids) {
    auto it = totals.find(name);
    if (it == totals.end()) continue;
    grids.push_back({{"name", name},
                     {"runs", it->second.runs},
                     {"particle_steps", it->second.particle_steps},
                     {"estimated_core_hours", it->second.seconds / 3600.0}});
  }
  out["grids"] = std::move(grids);
  const double seconds = cost.seconds(c);
  out["totals"] = {{"runs", c.runs.size()},
                   {"particle_steps", c.particle_steps()},
                   {"estimated_seconds", seconds},
                   {"estimated_core_hours", seconds / 3600.0}};
  nlohmann::json measurements = nlohmann::json::array();
  for (const auto& m : cost.measurements()) {
    if (cost.is_fixed()) {
      measurements.push_back({{"particle_steps_per_second", m.particle_steps_per_second}});
      continue;
    }
    measurements.push_back(
        {{"nu", m.nu},
         {"box", m.box},
         {"particles", m.particles},
         {"steps", m.steps},
         {"seconds", m.seconds},
         {"particle_steps_per_second", m.particle_steps_per_second},
         {"window_recording", m.window_recording},
         {"window_steps", m.window_steps},
         {"window_seconds", m.window_seconds},
         {"window_particle_steps_per_second", m.window_particle_steps_per_second},
         {"window_collisions", m.window_collisions},
         {"window_sample_rows", m.window_sample_rows},
         {"setup_seconds", m.setup_seconds_per_particle * static_cast<double>(m.particles)}});
  }
  out["cost_estimate"] = {
      {"method", cost.is_fixed()
                     ? "N x steps / the given speed (--rate)"
                     : "set-up + N x warm-up steps / warm-up speed + N x window steps / window "
                       "speed, measured on this machine (the window through a throw-away store "
                       "with the run's recording: store writes included), linear in nu between "
                       "the measured densities"},
      {"measurements", measurements}};
  out["warnings"] = c.warnings;
  for (const auto& w : cost.warnings()) out["warnings"].push_back(w);
  if (const planning::AutoWarmupBound b = planning::auto_warmup_bound(c, cost); b.runs > 0) {
    out["auto_warmup"] = {{"runs", b.runs},
                          {"assumed_first_warmup_strain", schema::kAutoFirstWarmupStrain},
                          {"max_extra_particle_steps", b.extra_particle_steps},
                          {"max_extra_seconds", b.extra_seconds}};
    out["warnings"].push_back(auto_warmup_text(b));
  }
  return out;
}

void print_plan(std::ostream& out, const runner::Campaign& c, const planning::CostModel& cost,
                bool summary) {
  out << "campaign " << c.name << " (" << c.file << "): " << c.runs.size() << " runs, seed "
      << c.seed << ", " << c.replicas << (c.replicas == 1 ? " replica" : " replicas") << "\n";
  if (!c.description.empty()) out << "  " << c.description << "\n";
  if (!summary) {
    // The parameters that vary in the campaign beyond the fixed columns (e, dt, ...), at the end.
    const auto varying = runner::varying_parameters(c);
    std::string extra;
    for (const auto* p : varying) extra += fmt::format(" {:>11}", p->name);
    out << fmt::format(
        "\n{:<16} {:<16} {:>3} {:>6} {:>5} {:>9} {:>11} {:>9} {:>6} {:>7} {:>10} {:>10} {:>10}{}\n",
        "id", "grid", "rep", "nu", "mu", "gamma_dot", "tau", "tau/gd^2", "L", "N", "steps",
        "part-steps", "est. cost", extra);
    for (const auto& run : c.runs) {
      const auto& s = run.spec.scene;
      const double ts = run.spec.tau_scaled();
      const std::string scaled = std::isfinite(ts) ? fmt::format("{:.4g}", ts) : "-";
      // Widths on numbers are right-aligned explicitly: fmt 9 pads inf and nan on the right.
      out << fmt::format(
          "{:<16} {:<16.16} {:>3} {:>6.4g} {:>5.3g} {:>9.3g} {:>11.4g} {:>9} {:>6.4g} {:>7} {:>10} "
          "{:>10.3g} {:>10}",
          run.id(), run.grid, run.spec.replica, s.nu, s.mu, s.gamma_dot, s.tau, scaled, s.box,
          run.particle_count(), run.steps(), run.particle_steps(),
          schema::duration_text(cost.seconds(run)));
      for (const auto* p : varying) out << fmt::format(" {:>11}", runner::value_text(*p, run.spec));
      out << "\n";
    }
  }
  out << "\n";
  out << fmt::format("{:<22} {:>6} {:>16} {:>18}\n", "grid", "runs", "particle-steps",
                     "est. core-hours");
  const auto totals = planning::totals_by_grid(c, cost);
  for (const auto& name : c.grids) {
    auto it = totals.find(name);
    if (it == totals.end()) continue;
    out << fmt::format("{:<22.22} {:>6} {:>16.3g} {:>18.3g}\n", name, it->second.runs,
                       it->second.particle_steps, it->second.seconds / 3600.0);
  }
  const double seconds = cost.seconds(c);
  out << fmt::format("{:<22} {:>6} {:>16.3g} {:>18.3g}  ({} on one core)\n", "total", c.runs.size(),
                     c.particle_steps(), seconds / 3600.0, schema::duration_text(seconds))
      << "\n";
  if (const planning::AutoWarmupBound b = planning::auto_warmup_bound(c, cost); b.runs > 0)
    out << auto_warmup_text(b) << "\n\n";
  if (cost.is_fixed()) {
    out << fmt::format(
        "cost is an estimate: N x steps / {:.3g} particle-steps/s (the given --rate)\n",
        cost.measurements().front().particle_steps_per_second);
  } else {
    out << "cost is an estimate: set-up + N x steps / the speeds measured on this machine, the "
           "warm-up's plain\nsteps and the window as the run records it, into a throw-away "
           "store (linear in nu between\nthe measured densities):\n";
    for (const auto& m : cost.measurements()) {
      out << fmt::format(
          "  nu = {:<6.4g} warm-up {:.3g}, window {:.3g} particle-steps/s ({}), "
          "set-up {:.2g} s  (L = {:.4g}, N = {})\n",
          m.nu, m.particle_steps_per_second, m.window_particle_steps_per_second, m.window_recording,
          m.setup_seconds_per_particle * static_cast<double>(m.particles), m.box,
          static_cast<unsigned long long>(m.particles));
    }
  }
}

// The accuracy model of --tolerance without --model: accuracy-model.toml next to the campaign
// file, else the one spinshear ships, installed (PREFIX/share/spinshear/campaigns/, beside
// PREFIX/bin/spinshear) or in the clone it was built in (campaigns/, three levels above
// build/<preset>/bin/spinshear). A usage error names every place looked in.
std::filesystem::path default_accuracy_model(const std::string& campaign_file) {
  namespace fs = std::filesystem;
  const std::string name = "accuracy-model.toml";
  std::vector<std::pair<std::string, fs::path>> candidates{
      {"beside the campaign", fs::path(campaign_file).parent_path() / name}};
  try {
    const fs::path bin = runner::current_executable().parent_path();
    candidates.emplace_back("installed",
                            bin.parent_path() / "share" / "spinshear" / "campaigns" / name);
    candidates.emplace_back("in the clone",
                            bin.parent_path().parent_path().parent_path() / "campaigns" / name);
  } catch (const std::exception&) {
    // Without /proc/self/exe only the campaign's folder is searched.
  }
  std::string looked;
  for (const auto& [where, c] : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c.lexically_normal();
    looked += (looked.empty() ? "" : ", ") + where + " " + c.lexically_normal().string();
  }
  throw CLI::ValidationError("--model", "no accuracy model found: looked for " + name + " " +
                                            looked +
                                            "; give --model FILE, e.g. the clone's "
                                            "campaigns/accuracy-model.toml (written by spinshear "
                                            "report cost --write-model)");
}

void run_plan(const PlanOptions& o) {
  runner::Campaign campaign;
  try {
    runner::CampaignOptions options;
    if (!o.max_memory.empty()) {
      try {
        options.max_memory_bytes = schema::parse_memory_size(o.max_memory);
      } catch (const engine::SceneError& e) {
        throw engine::SceneError("--max-memory", e.what());
      }
    }
    campaign = runner::load_campaign(o.file, options);
  } catch (const runner::CampaignError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.to_string() << "\n";
    const std::size_t n = e.diagnostics().size();
    std::cerr << "spinshear plan: " << n << (n == 1 ? " error" : " errors") << " in " << o.file
              << "; nothing planned\n";
    throw CLI::RuntimeError(2);
  }
  if (!o.tolerance.empty()) {
    ToleranceOptions t;
    t.tolerance = parse_tolerance(o.tolerance);
    if (o.confidence) t.confidence = *o.confidence;
    t.model = o.model.empty() ? default_accuracy_model(o.file) : std::filesystem::path(o.model);
    t.write = o.write;
    // Before the model is fitted or anything computed: never a store, never an input.
    if (!o.write.empty()) schema::check_output_file(t.write, "--write", {o.file, t.model});
    t.summary = o.summary;
    plan_to_tolerance(std::cout, campaign, t);
    return;
  }
  for (const auto& [given, name] :
       {std::pair{!o.write.empty(), "--write"}, std::pair{!o.model.empty(), "--model"},
        std::pair{o.confidence.has_value(), "--confidence"}})
    if (given) throw CLI::ValidationError(name, "goes with --tolerance");
  if (o.rate && !(*o.rate > 0.0))
    throw CLI::ValidationError("--rate", "must be > 0 particle-steps/s");
  const planning::CostModel cost =
      o.rate ? planning::CostModel::fixed(*o.rate)
             : planning::calibrate(campaign, planning::CalibrationOptions{o.calibration_seconds});
  // The collision rates of the states that record them, measured like the speed (none with
  // --rate: the plan then runs nothing).
  std::optional<planning::CollisionRates> rates;
  if (!o.rate) {
    auto last =
        std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    rates = planning::measure_collision_rates(
        campaign, {}, [last](std::size_t done, std::size_t total) {
          const auto now = std::chrono::steady_clock::now();
          if (done < total && now - *last < std::chrono::seconds(2)) return;
          *last = now;
          std::cerr << "spinshear plan: measured the collision rates of " << done << " of " << total
                    << " states\n";
        });
  }
  const planning::CollisionRates* measured = rates ? &*rates : nullptr;
  if (o.json) {
    nlohmann::json plan = plan_json(campaign, cost);
    plan["disk"] = disk_plan_json(campaign, measured);
    if (rates)
      for (const auto& w : rates->warnings) plan["warnings"].push_back(w);
    std::cout << plan.dump(2) << "\n";
    return;
  }
  print_plan(std::cout, campaign, cost, o.summary);
  print_disk_plan(std::cout, campaign, measured);
  for (const auto& w : campaign.warnings) std::cerr << "spinshear plan: warning: " << w << "\n";
  for (const auto& w : cost.warnings()) std::cerr << "spinshear plan: warning: " << w << "\n";
  if (rates)
    for (const auto& w : rates->warnings) std::cerr << "spinshear plan: warning: " << w << "\n";
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Validate a campaign file and list its runs with their estimated cost (runs nothing)");
  cmd->add_option("file", options->file, "campaign file (TOML, see docs/campaigns.md)")
      ->required()
      ->check(regular_file);
  cmd->add_flag("--json", options->json, "print the plan as one JSON object");
  cmd->add_flag("--summary", options->summary, "only the totals per grid block, not every run");
  cmd->add_option("--max-memory", options->max_memory,
                  "refuse a plan or a run whose estimated memory is beyond SIZE (bytes, or with "
                  "K, M, G, T); default: the machine's memory")
      ->check(non_empty);
  cmd->add_option("--calibration-seconds", options->calibration_seconds,
                  "wall-clock budget of the speed calibration")
      ->capture_default_str()
      ->check(finite_range(0.01, 60.0));
  cmd->add_option("--rate", options->rate,
                  "engine speed [particle-steps/s] to use instead of calibrating")
      ->check(finite_above(0.0, std::numeric_limits<double>::infinity()));
  cmd->add_option("--tolerance", options->tolerance,
                  "propose per grid point the cheapest dt, L, warm-up and window that the "
                  "measured accuracy model says reach this relative error (e.g. 5%) on "
                  "sigma~+-, p~, Phi~, T~, g0 (twice it on beta_eff), beside the file's settings")
      ->check(non_empty);
  cmd->add_option("--confidence", options->confidence,
                  "with --tolerance: count the statistical error at this many standard errors "
                  "(1: about 68 % of runs within the tolerance where noise dominates, 2: about "
                  "95 %; default 1); the windows grow as its square")
      ->check(finite_range(0.5, 4.0));
  cmd->add_option("--model", options->model,
                  "the accuracy model (default: accuracy-model.toml next to the campaign file, "
                  "else the one spinshear ships: PREFIX/share/spinshear/campaigns/ when "
                  "installed, the clone's campaigns/ when built; written by spinshear report "
                  "cost --write-model)")
      ->check(regular_file);
  cmd->add_option("--write", options->write,
                  "with --tolerance: write the campaign with the proposed settings (as "
                  "[[override]] blocks, named after the file) to this file")
      ->check(non_empty);
  cmd->callback([options]() { run_plan(*options); });
}

}  // namespace spinshear::apps
