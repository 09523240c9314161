#pragma once
// Accuracy models whose laws are known exactly, for the planning tests: runs of one synthetic
// state (ν = 0.7, μ = 0.3, γ̇ = 1e-3, τ̃/γ̇² = 10), knob series with exact deviations, the report
// they make, and a model of it with a torque-free twin for a two-point campaign.
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "spinshear/planning/accuracy_model.hpp"
#include "spinshear/planning/cost_report.hpp"

namespace spinshear::test_support {

using namespace planning;

// A run of the synthetic state ν = 0.7, μ = 0.3, γ̇ = 1e-3, τ̃/γ̇² = 10 at Δt, L, window.
inline analysis::RunRecord synthetic_run(double dt, double box, double window) {
  analysis::RunRecord r;
  r.run_id = "synthetic";
  r.nu = r.nu_requested = 0.7;
  r.mu = 0.3;
  r.gamma_dot = 1e-3;
  r.tau_scaled = 10.0;
  r.tau = 10.0 * 1e-6;
  r.dt = dt;
  r.box = box;
  r.particles = static_cast<std::uint64_t>(std::lround(0.7 * box * box / M_PI));
  r.warmup_steps = static_cast<std::uint64_t>(std::lround(3.0 / (dt * 1e-3)));
  r.measure_steps = static_cast<std::uint64_t>(std::lround(window / (dt * 1e-3)));
  r.steps = r.warmup_steps + r.measure_steps;
  r.cpu_seconds = 2e-8 * static_cast<double>(r.particles) * static_cast<double>(r.steps);
  return r;
}

// A series of one knob whose σ̃_+ deviates by exactly `deviation(value)` with noise `noise`,
// every other quantity left out (not compared).
inline planning::CostSeries series(planning::Knob knob, const std::vector<double>& values,
                                   const std::vector<analysis::RunRecord>& runs,
                                   const std::function<double(double)>& deviation, double noise,
                                   double spread = std::numeric_limits<double>::quiet_NaN()) {
  CostSeries s;
  s.state = "nu = 0.7, mu = 0.3, gamma_dot = 0.001, tau_scaled = 10";
  s.knob = knob;
  s.compared[static_cast<std::size_t>(Quantity::sigma_plus)] = true;
  for (std::size_t k = 0; k < values.size(); ++k) {
    CostPoint p;
    p.knob = knob;
    p.value = values[k];
    p.run = &runs[k];
    p.runs = {&runs[k], &runs[k]};
    p.reference = k + 1 == values.size();
    auto& c = p.quantities[static_cast<std::size_t>(Quantity::sigma_plus)];
    c.value = {1.0, 0.0};
    c.spread = spread;
    c.deviation = {p.reference ? 0.0 : deviation(values[k]), noise};
    s.points.push_back(p);
  }
  return s;
}

struct SyntheticReport {
  std::vector<analysis::RunRecord> dt_runs, box_runs, window_runs;
  planning::CostReport report;
};

// Δt bias 10 (Δt² − Δt_ref²), box bias 3 (1/L − 1/L_ref), noise 1e-4; the window series has
// replica spreads 0.02 at L = 60 and W = 2, 5, 10.
inline void build(SyntheticReport& s) {
  s.dt_runs = {synthetic_run(0.04, 60, 5), synthetic_run(0.02, 60, 5), synthetic_run(0.01, 60, 5)};
  s.box_runs = {synthetic_run(0.02, 30, 5), synthetic_run(0.02, 60, 5), synthetic_run(0.02, 80, 5)};
  s.window_runs = {synthetic_run(0.02, 60, 2), synthetic_run(0.02, 60, 5),
                   synthetic_run(0.02, 60, 10)};
  s.report.series.push_back(series(
      Knob::time_step, {0.04, 0.02, 0.01}, s.dt_runs,
      [](double dt) { return 10.0 * (dt * dt - 0.01 * 0.01); }, 1e-4));
  s.report.series.push_back(series(
      Knob::box, {30, 60, 80}, s.box_runs, [](double L) { return 3.0 * (1 / L - 1 / 80.0); },
      1e-4));
  s.report.series.push_back(series(
      Knob::window, {2, 5, 10}, s.window_runs, [](double) { return 0.0; }, 1e-4, 0.02));
}

inline constexpr const char* kTwoPointCampaign = R"(
[campaign]
name = "two-points"
seed = 1

[scene]
box = 200.0
dt = 0.01
gamma_dot = 1e-3
warmup_strain = 20.0
measure_strain = 50.0

[[grid]]
name = "sweep"
nu = [0.7]
mu = [0.3]
tau_scaled = [0.0, 10.0]
)";

// The synthetic state with a torque-free twin, so that both points of kTwoPointCampaign have a
// state of their own torque.
inline planning::AccuracyModel two_point_model() {
  SyntheticReport s;
  build(s);
  AccuracyModel model = fit_accuracy_model(s.report, "synthetic");
  ModelState without = model.states.front();
  without.torque = false;
  without.tau_scaled = 0;
  model.states.push_back(without);
  return model;
}

}  // namespace spinshear::test_support
