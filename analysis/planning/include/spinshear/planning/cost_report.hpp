#pragma once
// What accuracy costs: for every knob that trades accuracy for time — Δt, the box L, the
// measurement window, the warm-up, and (in older campaigns) the sampling interval and the
// friction rule —
// the deviation of the figures' quantities (σ̃_±, p̃, Φ̃, T̃, g0, β_eff) from the most accurate
// setting of that knob, told apart from noise by the spread of the replicas, next to each
// setting's CPU seconds and particle-steps. The runs of one state (ν, μ, γ̇, τ̃) are grouped
// into settings (the replicas of one Δt, L, window, interval and rule) and sorted into one
// series per knob: the settings that differ from the state's baseline (the most common value of
// every knob) in that knob alone.
#include <array>
#include <string>
#include <vector>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"

namespace spinshear::planning {

enum class Knob { time_step, box, window, sampling, friction, warmup };
inline constexpr std::size_t kKnobCount = 6;
inline constexpr std::array<Knob, kKnobCount> kKnobs = {
    Knob::time_step, Knob::box, Knob::window, Knob::sampling, Knob::friction, Knob::warmup};
const char* name(Knob knob);
/// The unit of a knob's value at `run`'s state: "t_col", "a", "strain" (a time when γ̇ = 0),
/// "steps", "rule".
const char* unit(Knob knob, const analysis::RunRecord& run);

/// The quantities the figures show, compared per setting.
enum class Quantity { sigma_plus, sigma_minus, pressure, Phi, temperature, g0, beta_eff };
inline constexpr std::size_t kQuantityCount = 7;
inline constexpr std::array<Quantity, kQuantityCount> kQuantities = {
    Quantity::sigma_plus,  Quantity::sigma_minus, Quantity::pressure, Quantity::Phi,
    Quantity::temperature, Quantity::g0,          Quantity::beta_eff};
/// "sigma_plus", "sigma_minus", "p", "Phi", "T", "g0", "beta_eff": the keys of the model file.
const char* name(Quantity quantity);
/// Its symbol in the Markdown: "σ̃_+", ..., "β_eff".
const char* symbol(Quantity quantity);
/// The tolerance on `quantity` for a base tolerance: twice the base for β_eff (whose
/// uncertainty is the largest: 10 % where the others get 5 %), the base for the others.
double tolerance_of(Quantity quantity, double base);

/// One run's value of `quantity` with its block-average standard error: the Bagnold value of
/// σ_±, p, Φ, T_t (§6), g0 from g(r), and β_eff fitted to this run alone (§9; no error; none
/// when the fit is pinned at β = ±1).
analysis::Estimate measured(const analysis::RunRecord& run, Quantity quantity);

/// The replicas of one knob value in one knob's series.
struct CostPoint {
  Knob knob = Knob::time_step;
  double value = 0;  ///< Δt [t], L [a], window [strain or t], interval [steps], 0 capped / 1 sign
  std::string value_text;  ///< e.g. "0.0025", "200", "sign"
  bool reference = false;  ///< the knob's most accurate setting in this series
  std::vector<const analysis::RunRecord*> runs;  ///< the replicas (at least one)
  const analysis::RunRecord* run = nullptr;  ///< the first replica (its settings are the point's)
  double particle_steps = 0;                 ///< N × steps of one run
  double cpu_seconds = 0;                    ///< mean CPU seconds of one run (NaN when not stored)
  double wall_seconds = 0;                   ///< mean wall seconds of one run
  /// One quantity of the point.
  struct Compared {
    analysis::Estimate value;  ///< replica mean, with the block-average error of that mean
    /// Standard deviation of the replicas' values (NaN below two replicas), relative to the
    /// reference's |x_ref|.
    double spread = std::numeric_limits<double>::quiet_NaN();
    /// (x − x_ref) / |x_ref| (signed; 0 for the reference itself), with `error` the noise of
    /// that difference: sqrt(se² + se_ref²) / |x_ref|, se the larger of the replicas' standard
    /// error (spread/√n) and the block-average error of the mean.
    analysis::Estimate deviation;
  };
  std::array<Compared, kQuantityCount> quantities;
  const Compared& operator[](Quantity q) const { return quantities[static_cast<std::size_t>(q)]; }
  analysis::Estimate energy_balance;  ///< |Φ − D − D_n| / (D + D_n), replica mean
};

struct CostSeries {
  std::string state;  ///< "nu = 0.7, mu = 0.3, gamma_dot = 0.001, tau_scaled = 10"
  Knob knob = Knob::time_step;
  std::vector<CostPoint> points;  ///< ordered from the cheapest to the most accurate value
  /// Quantities compared here: those whose reference value differs from zero by more than
  /// five of its standard errors (σ̃_− without torque is zero: nothing to be relative to).
  std::array<bool, kQuantityCount> compared{};
};

/// The settings of one state, grouped: what the model is fitted to.
struct CostState {
  std::string state;
  const analysis::RunRecord* example = nullptr;  ///< a run of the state (its ν, μ, γ̇, torque)
  std::vector<const CostSeries*> series;
};

/// Within a tolerance: every compared quantity has |deviation| + its noise ≤ its tolerance.
bool within(const CostPoint& point, const CostSeries& series, double tolerance);

struct Recommendation {
  std::string state;
  Knob knob;
  double tolerance;                      ///< base tolerance (β_eff: twice it)
  const CostPoint* choice = nullptr;     ///< the cheapest point within the tolerance
  const CostPoint* reference = nullptr;  ///< the series' reference
};

struct CostReport {
  std::vector<CostSeries> series;
  std::vector<Recommendation> recommendations;
  std::vector<std::string> notes;  ///< states or knobs that could not be compared, and why
  analysis::Table table{"cost", "Accuracy versus cost per knob"};
  std::vector<CostState> states() const;
};

struct CostReportOptions {
  std::vector<double> tolerances = {0.05};  ///< base tolerances of the recommendations
};

/// Sorts the campaign's runs into knob series and compares them. Throws std::invalid_argument
/// when no state has two settings that differ in one knob.
CostReport cost_report(const analysis::Campaign& campaign, const CostReportOptions& options = {});

/// Cost of a point: its CPU seconds when stored, otherwise its wall seconds.
double cost_seconds(const CostPoint& point);

/// The report as Markdown: one table per state and knob, then the recommendations
/// ("for 5 % … use …; it costs …"). `machine` says where it was measured.
std::string cost_markdown(const CostReport& report, const std::string& machine);

/// Writes `<directory>/cost_error_vs_seconds.gp` and runs gnuplot on it; returns the PNG path.
std::filesystem::path plot_cost(const CostReport& report, const std::filesystem::path& directory);

}  // namespace spinshear::planning
