#include "summary_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <variant>

#include "spinshear/schema/parameters.hpp"

namespace spinshear::apps {

using engine::Observable;

namespace {
nlohmann::json estimate_json(const engine::BlockEstimate& e) {
  return {{"mean", e.mean},
          {"stderr", e.standard_error},
          {"blocks", e.blocks},
          {"block_length", e.block_length},
          {"converged", e.converged}};
}

// Bagnold normalisation (§6): stresses by m γ̇², power by m γ̇³, temperatures by (a γ̇)².
double bagnold_scale(std::string_view unit, double gamma_dot) {
  if (unit == "m/t^2") return 1.0 / (gamma_dot * gamma_dot);
  if (unit == "m/t^3") return 1.0 / (gamma_dot * gamma_dot * gamma_dot);
  if (unit == "a^2/t^2") return 1.0 / (gamma_dot * gamma_dot);
  if (unit == "1/t") return 1.0 / gamma_dot;
  return 1.0;
}
}  // namespace

nlohmann::json summary_json(const schema::RunSpec& spec, const engine::Summary& summary,
                            const RunFacts& facts) {
  const engine::Scene& scene = spec.scene;
  nlohmann::json j;
  j["N"] = scene.particle_count();
  j["nu"] = scene.realised_nu();
  // The parameters under their JSON keys, as the registry lists them.
  for (const auto& p : schema::parameters()) {
    if (p.json_key.empty()) continue;
    std::visit(
        [&](const auto& value) {
          if constexpr (!std::is_same_v<std::decay_t<decltype(value)>, std::monostate>)
            j[p.json_key] = value;
        },
        p.stored(spec));
  }
  j["steps"] = facts.steps;
  j["wall_seconds"] = facts.wall_seconds;
  j["particle_steps_per_second"] = facts.particle_steps_per_second;
  j["neighbour_builds"] = facts.neighbour_builds;
  j["samples"] = summary.samples;
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const auto o = static_cast<Observable>(k);
    j[std::string(engine::name(o))] = estimate_json(summary[o]);
  }
  j["g0"] = estimate_json(summary.g0);
  j["g0"]["fit_width"] = summary.g0_fit_width;
  j["max_overlap"] = summary.max_overlap;
  j["profile_deviation"] = summary.profile_deviation;
  if (scene.gamma_dot > 0) {
    j["r"] = estimate_json(summary[Observable::R]);
    j["r"]["mean"] = summary[Observable::R].mean / scene.gamma_dot;
    j["r"]["stderr"] = summary[Observable::R].standard_error / scene.gamma_dot;
  }
  return j;
}

void print_summary_table(std::ostream& out, const engine::Scene& scene,
                         const engine::Summary& summary, const RunFacts& facts) {
  out << fmt::format(
      "N = {}, nu = {:.4f}, mu = {:g}, gamma_dot = {:g}, tau = {:g}, L = {:g}, dt = {:g}\n",
      scene.particle_count(), scene.realised_nu(), scene.mu, scene.gamma_dot, scene.tau, scene.box,
      scene.dt);
  out << fmt::format("{} steps in {:.2f} s: {:.3g} particle-steps/s; {} samples\n\n", facts.steps,
                     facts.wall_seconds, facts.particle_steps_per_second, summary.samples);
  const bool bagnold = scene.gamma_dot > 0;
  out << fmt::format("{:<26} {:>14} {:>11} {:>7} {:<8} {:>14}\n", "observable", "mean", "stderr",
                     "blocks", "unit", bagnold ? "Bagnold" : "");
  auto row = [&](std::string_view name, std::string_view unit, const engine::BlockEstimate& e) {
    // Widths on numbers are right-aligned explicitly: fmt 9 pads inf and nan on the right.
    const std::string normalised =
        bagnold ? fmt::format("{:>14.5g}", e.mean * bagnold_scale(unit, scene.gamma_dot)) : "";
    out << fmt::format("{:<26} {:>14.6g} {:>11.3g} {:>7} {:<8} {}{}\n", name, e.mean,
                       e.standard_error, e.blocks, unit, normalised,
                       e.converged ? "" : "  (window short)");
  };
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const auto o = static_cast<Observable>(k);
    row(engine::name(o), engine::unit(o), summary[o]);
  }
  row("g0", "1", summary.g0);
  out << fmt::format(
      "\nmax overlap {:.3g} a; shear profile deviation {:.3g} (rms of (v_x - affine) / "
      "(gamma_dot L / 2))\n",
      summary.max_overlap, summary.profile_deviation);
}

}  // namespace spinshear::apps
