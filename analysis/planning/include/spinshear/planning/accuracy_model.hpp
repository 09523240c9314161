#pragma once
// The accuracy model: per measured state (ν, μ, with or without torque), error laws fitted to
// an accuracy campaign's knob series (campaigns/accuracy.toml, `report cost --write-model`), so
// that `spinshear plan --tolerance` can choose Δt, L and the window of a study from
// measurements instead of typed-in constants (docs/accuracy.md).
//
// For a quantity q, the relative error of one run with time step Δt, box L and window W
// (strain), averaged over R replicas, against the state's reference setting (its smallest Δt
// and largest L, taken as exact), is bounded by
//   e_q = a_q (Δt^p_q − Δt_ref^p_q)  +  b_q (1/L − 1/L_ref)  +  k_q / sqrt(W L² R)
// (time-step bias, finite-size bias, statistical error; a bias term is 0 below Δt_ref or above
// L_ref). The laws are upper bounds: a_q and
// b_q are weighted least-squares fits to the measured deviations from the reference plus one
// standard error of the fit (a bias hidden in the noise is bounded by it), k_q the larger of
// the runs' block-average errors and the replicas' spread, both scaled to W L² = 1.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "spinshear/planning/cost_report.hpp"

namespace spinshear::planning {

struct ErrorLaw {
  bool compared = false;     ///< false: q is zero at this state (σ̃_− without torque), no law
  double dt_amplitude = 0;   ///< a: time-step bias a (Δt^p − Δt_ref^p)
  double dt_exponent = 1;    ///< p in [1, 3], fitted when the largest Δt deviates, else 1
  double box_amplitude = 0;  ///< b [a]: finite-size bias b (1/L − 1/L_ref)
  double statistics = 0;     ///< k [strain^1/2 a]: statistical error k / sqrt(W L² R)
};

struct ModelState {
  double nu = 0, mu = 0, gamma_dot = 0, tau_scaled = 0;
  /// The restitution e of the state's runs (the key `restitution`; a file without it: e = 1,
  /// the only value the accuracy campaigns measured before it was written).
  double restitution = 1;
  bool torque = false;
  /// The shortest measured warm-up [strain] whose runs deviate from the longest one's by no
  /// more than twice their noise (the baseline's when no warm-up was varied).
  double warmup_strain = 0;
  double dt_min = 0, dt_max = 0;          ///< the measured range of Δt
  double box_min = 0, box_max = 0;        ///< of L [a]
  double window_min = 0, window_max = 0;  ///< of the window [strain]
  /// The shortest measured window without a significant deviation (> 2 noise) from the
  /// longest: a shorter one is still in the transient, whatever its statistics.
  double window_floor = 0;
  double cpu_seconds_per_particle_step = 0;  ///< measured: median over the state's runs
  std::size_t runs = 0;
  /// What this state was fitted from, when the model was assembled from more than one campaign
  /// (update_accuracy_model); empty: the model's source.
  std::string source;
  std::array<ErrorLaw, kQuantityCount> laws;
  const ErrorLaw& operator[](Quantity q) const { return laws[static_cast<std::size_t>(q)]; }
  std::string text() const;  ///< "nu = 0.7, mu = 0.3, torque (tau_scaled = 10)", ", e = 0.9"
                             ///< after mu where e != 1
};

struct AccuracyModel {
  std::string source;  ///< what it was fitted from
  std::vector<ModelState> states;
};

/// Fits the laws to every state of the report that has a Δt, a box and a window series.
/// Throws std::invalid_argument when no state has all three.
AccuracyModel fit_accuracy_model(const CostReport& report, const std::string& source);

/// `fitted` replaces the states of `old` it measured again (same ν, μ and torque or its
/// absence); the other states of `old` are kept, but a kept state whose (ν, μ) `fitted` measured
/// with the other torque takes that state's warm-up, window floor and per-quantity statistics
/// where they are larger (conservative: the re-measurement had more replicas). Every state then
/// names its source, and the model's source lists them all.
AccuracyModel update_accuracy_model(const AccuracyModel& old, const AccuracyModel& fitted);

/// The bound e_q of the header for one run setting (R replicas averaged), its statistical term
/// taken at `standard_errors` standard errors (1: the header's; 2: about 95 % of runs stay
/// inside the bound where the noise is Gaussian); NaN when q is not compared at the state.
double predicted_error(const ModelState& state, Quantity quantity, double dt, double box,
                       double window, double replicas, double standard_errors = 1.0);

/// The model as the TOML of campaigns/accuracy-model.toml.
std::string accuracy_model_toml(const AccuracyModel& model);
/// Reads such a file. Throws std::runtime_error naming the file and the key on a bad file.
AccuracyModel read_accuracy_model(const std::filesystem::path& file);

/// The law table of the model as Markdown (docs/accuracy.md).
std::string accuracy_model_markdown(const AccuracyModel& model);

}  // namespace spinshear::planning
