#pragma once
// What accuracy costs in time: for every knob that trades accuracy for time — Δt, the box L, the
// measurement window, the sampling interval, the friction rule — the error of σ̃_+, σ̃_−, g0 and
// β̄ against the most accurate setting of that knob, and |Φ − D|/D of each run, next to the
// run's wall seconds and particle-steps. The runs of one state (ν, μ, γ̇, τ̃) are sorted into
// one series per knob: the runs that differ from the state's baseline (the most common value of
// every knob) in that knob alone.
#include <string>
#include <vector>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"

namespace spinshear::analysis {

enum class Knob { time_step, box, window, sampling, friction };
const char* name(Knob knob);

/// One run in one knob's series.
struct CostPoint {
  Knob knob = Knob::time_step;
  double value = 0;  ///< Δt [t], L [a], window [strain or t], interval [steps], 0 capped / 1 sign
  std::string value_text;  ///< e.g. "0.0025", "200", "sign"
  bool reference = false;  ///< the knob's most accurate setting in this series
  const RunRecord* run = nullptr;
  double particle_steps = 0;
  double wall_seconds = 0;
  /// Per compared quantity: the run's value, and its relative deviation from the reference
  /// |x − x_ref| / |x_ref| with the error sqrt(e² + e_ref²) / |x_ref| (0 ± e_ref/|x_ref| for the
  /// reference itself).
  struct Compared {
    Estimate value;
    Estimate relative_error;
  };
  Compared sigma_plus, sigma_minus, g0, beta_bar;
  Estimate energy_balance;  ///< |Φ − D| / D of the run itself, with its error
};

struct CostSeries {
  std::string state;  ///< "nu = 0.7, mu = 0.3, gamma_dot = 0.001, tau_scaled = 10"
  Knob knob = Knob::time_step;
  std::vector<CostPoint> points;  ///< ordered from the cheapest to the most accurate value
};

struct Recommendation {
  std::string state;
  Knob knob;
  double tolerance;                      ///< relative error on σ̃_+
  const CostPoint* choice = nullptr;     ///< the cheapest point within the tolerance
  const CostPoint* reference = nullptr;  ///< the series' reference
};

struct CostReport {
  std::vector<CostSeries> series;
  std::vector<Recommendation> recommendations;
  std::vector<std::string> notes;  ///< states or knobs that could not be compared, and why
  Table table{"cost", "Accuracy versus cost per knob"};
};

struct CostReportOptions {
  std::vector<double> tolerances = {0.05, 0.1};  ///< on σ̃_+, for the recommendations
  std::size_t theta_bins = 30;
};

/// Sorts the campaign's runs into knob series and compares them. Throws std::invalid_argument
/// when no state has two runs that differ in one knob.
CostReport cost_report(const Campaign& campaign, const CostReportOptions& options = {});

/// The report as Markdown: one table per state and knob, then the recommendations
/// ("for 5% on σ̃_+ … use …; it costs …"). `machine` says where it was measured.
std::string cost_markdown(const CostReport& report, const std::string& machine);

/// Writes `<directory>/cost_error_vs_seconds.gp` and runs gnuplot on it; returns the PNG path.
std::filesystem::path plot_cost(const CostReport& report, const std::filesystem::path& directory);

}  // namespace spinshear::analysis
