#include "summary_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <variant>

#include "spinshear/schema/parameters.hpp"

namespace spinshear::apps {

using engine::Observable;

namespace {
nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json estimate_json(const engine::BlockEstimate& e) {
  const engine::DriftTest& d = e.drift;
  return {{"mean", number_or_null(e.mean)},
          {"stderr", number_or_null(e.standard_error)},
          {"blocks", e.blocks},
          {"block_length", e.block_length},
          {"converged", e.converged},
          // physics.md §13: last third − first third of the window, its error and their ratio
          {"stationary", d.stationary ? nlohmann::json(*d.stationary) : nlohmann::json(nullptr)},
          {"drift", number_or_null(d.difference)},
          {"drift_stderr", number_or_null(d.error)},
          {"drift_z", number_or_null(d.z)}};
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
  const bool bagnold = scene.gamma_dot > 0;
  nlohmann::json j;
  nlohmann::json units = nlohmann::json::object();
  // A number and its unit, in one place: "1" for a pure number or a count.
  auto put = [&](const std::string& key, nlohmann::json value, std::string_view unit) {
    j[key] = std::move(value);
    units[key] = unit.empty() ? "1" : std::string(unit);
  };
  // A block estimate with its unit and, under shear, its Bagnold-scaled mean and error as the
  // table prints them (physics.md §6).
  auto put_estimate = [&](const std::string& key, const engine::BlockEstimate& e,
                          std::string_view unit) {
    nlohmann::json estimate = estimate_json(e);
    estimate["unit"] = std::string(unit);
    if (bagnold) {
      const double scale = bagnold_scale(unit, scene.gamma_dot);
      estimate["bagnold"] = e.mean * scale;
      estimate["bagnold_stderr"] = e.standard_error * scale;
    }
    put(key, std::move(estimate), unit);
  };
  j["schema_version"] = kSummaryJsonSchemaVersion;
  put("N", scene.particle_count(), "");
  put("nu", scene.realised_nu(), "");
  // The parameters under their JSON keys, with their units, as the registry lists them.
  for (const auto& p : schema::parameters()) {
    if (p.json_key.empty()) continue;
    std::visit(
        [&](const auto& value) {
          using Value = std::decay_t<decltype(value)>;
          if constexpr (std::is_same_v<Value, double>)
            put(p.json_key, std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr),
                p.unit);
          else if constexpr (std::is_same_v<Value, std::uint64_t>)
            put(p.json_key, value, p.unit);
          else if constexpr (!std::is_same_v<Value, std::monostate>)
            j[p.json_key] = value;  // text: no unit
          else
            put(p.json_key, nullptr, p.unit);  // does not apply to this run (a cap unused)
        },
        p.stored(spec));
  }
  put("steps", facts.steps, "steps");
  // The warm-up the window started after; with warmup_strain = "auto" the one the drift test
  // chose (physics.md §13).
  put("warmup_steps", facts.warmup_steps, "steps");
  if (bagnold)
    put("warmup_strain", static_cast<double>(facts.warmup_steps) * scene.gamma_dot * scene.dt, "");
  j["warmup_auto"] = spec.auto_warmup.active;
  put("wall_seconds", facts.wall_seconds, "s");
  put("particle_steps_per_second", facts.particle_steps_per_second, "1/s");
  put("neighbour_builds", facts.neighbour_builds, "");
  put("samples", summary.samples, "");
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const auto o = static_cast<Observable>(k);
    put_estimate(std::string(engine::name(o)), summary[o], engine::unit(o));
  }
  put_estimate("g0", summary.g0, "1");
  const engine::ContactWindowChoice& w = summary.g0_window;
  j["g0"]["window"] = number_or_null(w.window);
  j["g0"]["peak_width"] = number_or_null(w.peak_width);  // null: no peak (a dilute gas)
  j["g0"]["bins"] = engine::ContactLadder::kFitBins;
  j["g0"]["stability"] = {{"half_window", number_or_null(w.half_window)},
                          {"double_window", number_or_null(w.double_window)},
                          {"half_bins", number_or_null(w.half_bins)},
                          {"double_bins", number_or_null(w.double_bins)},
                          {"half_window_stderr", number_or_null(w.half_window_error)},
                          {"double_window_stderr", number_or_null(w.double_window_error)}};
  put_estimate("g0_fit", summary.g0_fit, "1");
  j["g0_fit"]["fit_width"] = summary.g0_fit_width;
  put("max_overlap", summary.max_overlap, "a");
  put("profile_deviation",
      std::isnan(summary.profile_deviation) ? nlohmann::json(nullptr)
                                            : nlohmann::json(summary.profile_deviation),
      "");
  if (bagnold) {
    // r = R/γ̇ (physics.md §11): a pure number; its Bagnold value is itself.
    nlohmann::json r = estimate_json(summary[Observable::R]);
    r["mean"] = summary[Observable::R].mean / scene.gamma_dot;
    r["stderr"] = summary[Observable::R].standard_error / scene.gamma_dot;
    r["unit"] = "1";
    put("r", std::move(r), "");
  }
  j["units"] = std::move(units);
  return j;
}

void print_summary_table(std::ostream& out, const schema::RunSpec& spec,
                         const engine::Summary& summary, const RunFacts& facts) {
  const engine::Scene& scene = spec.scene;
  out << fmt::format("N = {}, nu = {:.4f}, mu = {:g}, gamma_dot = {:g}, tau = {:g}",
                     scene.particle_count(), scene.realised_nu(), scene.mu, scene.gamma_dot,
                     scene.tau);
  if (scene.gamma_dot > 0)
    out << fmt::format(" (tau_scaled = tau/gamma_dot^2 = {:g})",
                       scene.tau / (scene.gamma_dot * scene.gamma_dot));
  out << fmt::format(", L = {:g}, dt = {:g}", scene.box, scene.dt);
  for (const schema::Parameter* p : schema::state_parameters()) {
    if (p->axis || p->name == "box" || p->name == "dt" || !p->stored) continue;
    const schema::ParameterValue v = p->stored(spec);
    if (v == p->default_value) continue;
    const auto* text = std::get_if<std::string>(&v);
    out << ", " << p->name << " = " << (text ? *text : schema::to_text(v));
  }
  out << "\n";
  out << fmt::format("{} steps in {:.2f} s: {:.3g} particle-steps/s; {} samples\n\n", facts.steps,
                     facts.wall_seconds, facts.particle_steps_per_second, summary.samples);
  const bool bagnold = scene.gamma_dot > 0;
  out << fmt::format("{:<26} {:>14} {:>11} {:>7} {:<8} {:>14}\n", "observable", "mean", "stderr",
                     "blocks", "unit", bagnold ? "Bagnold" : "");
  auto row = [&](std::string_view name, std::string_view unit, const engine::BlockEstimate& e) {
    // Widths on numbers are right-aligned explicitly: fmt 9 pads inf and nan on the right.
    const std::string normalised =
        bagnold ? fmt::format("{:>14.5g}", e.mean * bagnold_scale(unit, scene.gamma_dot)) : "";
    const std::string drift = e.drift.stationary && !*e.drift.stationary
                                  ? fmt::format("  (drifts: z = {:.2g})", e.drift.z)
                                  : "";
    out << fmt::format("{:<26} {:>14.6g} {:>11.3g} {:>7} {:<8} {}{}{}\n", name, e.mean,
                       e.standard_error, e.blocks, unit, normalised,
                       e.converged ? "" : "  (window short)", drift);
  };
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const auto o = static_cast<Observable>(k);
    row(engine::name(o), engine::unit(o), summary[o]);
  }
  row("g0", "1", summary.g0);
  row("g0_fit", "1", summary.g0_fit);
  // γ̇ = 0: no affine profile to deviate from
  const std::string deviation = std::isnan(summary.profile_deviation)
                                    ? std::string("n/a")
                                    : fmt::format("{:.3g}", summary.profile_deviation);
  out << fmt::format(
      "\nmax overlap {:.3g} a; shear profile deviation {} (rms of (v_x - affine) / "
      "(gamma_dot L / 2))\n",
      summary.max_overlap, deviation);
  if (summary.gr_samples > 0)
    out << fmt::format(
        "contact value: g0 from a window of {:.3g} a ({} bins; contact peak half width {}); "
        "g0_fit over a fixed {:.3g} a\n",
        summary.g0_window.window, engine::ContactLadder::kFitBins,
        std::isfinite(summary.g0_window.peak_width)
            ? fmt::format("{:.3g} a", summary.g0_window.peak_width)
            : std::string("beyond the ladder: no peak"),
        summary.g0_fit_width);
  // The verdict is that of σ_+, p and T_t (engine::steady_state), as status, tables and the
  // auto warm-up judge; the other observables' drifts are listed as information.
  std::string deciding, others;
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const auto& d = summary.observables[k].drift;
    if (!d.stationary || *d.stationary) continue;
    const bool decides =
        std::find(engine::kSteadyStateObservables.begin(), engine::kSteadyStateObservables.end(),
                  Observable(k)) != engine::kSteadyStateObservables.end();
    std::string& list = decides ? deciding : others;
    list += (list.empty() ? "" : ", ") + std::string(engine::name(Observable(k)));
  }
  const std::optional<bool> steady = engine::steady_state(summary);
  if (!steady)
    out << "stationarity: not tested (fewer than " << engine::DriftSeries::kMinTestedBlocks
        << " blocks in the window)\n";
  else if (*steady)
    out << "stationary: sigma_plus, pressure and T_t do not drift beyond 3 standard errors "
           "between the window's first and last thirds (physics.md §13)\n";
  else
    out << "not stationary: " << deciding
        << " drift beyond 3 standard errors between the window's first and last thirds "
           "(physics.md §13)\n";
  if (!others.empty())
    out << "also beyond 3 standard errors (information; about 2 % of steady windows each): "
        << others << "\n";
}

}  // namespace spinshear::apps
