#pragma once
// Effective roughness β_eff of one (ν, μ) series (physics.md §9): the β at which Lun's
// theory fits the measured σ_+ and σ_− of all runs best, with its width Δβ.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "spinshear/analysis/theory.hpp"

namespace spinshear::analysis {

/// One run of the series: the measured inputs of Lun's theory and the measured stresses.
struct ShearRunStresses {
  LunInputs theory_inputs;            ///< measured T_t, T_r, g0, ν, ρ (its beta is ignored)
  double gamma_dot = 0.0;             ///< shear rate γ̇
  double mismatch = 0.0;              ///< R = γ̇/2 + ⟨ω⟩ (§4)
  double sigma_plus_measured = 0.0;   ///< σ_+^sim
  double sigma_minus_measured = 0.0;  ///< σ_−^sim
};

struct EffectiveRoughnessOptions {
  std::size_t scan_points = 201;  ///< bracketing scan of C(β) on an even grid over [−1, 1]
  double beta_tolerance = 1e-12;  ///< absolute tolerance on β of the local polish (NLopt LN_BOBYQA)
  double curvature_step = 0.01;   ///< spacing of the 5 samples of C used to fit the parabola
  /// Runs with |R/γ̇| ≤ this count as R = 0 and are left out of the σ_− term (§9).
  double zero_mismatch_tolerance = 0.0;
};

enum class EffectiveRoughnessStatus {
  interior_minimum,  ///< β_eff inside (−1, 1) with positive curvature: Δβ is meaningful
  /// C is smallest at β = −1: the theory wants β < −1; β_eff is the bound, not an estimate
  /// (takes precedence over no_curvature and holds for a single term too)
  minimum_at_lower_bound,
  /// The same at β = +1: the theory wants β > 1.
  minimum_at_upper_bound,
  /// Inside (−1, 1) but the fitted α ≤ 0: C is flat or concave, Δβ is infinite.
  no_curvature
};

struct EffectiveRoughness {
  double beta_eff = 0.0;  ///< argmin of C over [−1, 1]
  /// The misfit width sqrt(C_min/α): C(β_eff ± Δβ) ≈ 2 C_min. How far β may move before the
  /// misfit doubles, not a statistical error (that is beta_eff_error). NaN for a single term,
  /// where C_min = 0 can be reached exactly and the width says nothing.
  double delta_beta = 0.0;
  /// Statistical uncertainty of β_eff propagated from the errors of the inputs (filled by
  /// effective_roughness_uncertainty; NaN until then, and left NaN by analyse_series for a fit
  /// at its bound, whose pinned refits would spread by ~0).
  double beta_eff_error = std::numeric_limits<double>::quiet_NaN();
  double C_min = 0.0;                 ///< C(β_eff)
  double alpha = 0.0;                 ///< curvature of C ≈ α (β − β_eff)² + C_min
  std::size_t runs_used = 0;          ///< runs contributing the σ_+ term
  std::size_t sigma_minus_terms = 0;  ///< runs contributing the σ_− term (R ≠ 0, σ_−^sim ≠ 0)
  EffectiveRoughnessStatus status = EffectiveRoughnessStatus::interior_minimum;
  std::string message;  ///< what was left out and why, and any boundary or curvature remark

  /// The minimum lies on β = ±1: β_eff is where the range ends, not a measured roughness.
  [[nodiscard]] bool at_bound() const {
    return status == EffectiveRoughnessStatus::minimum_at_lower_bound ||
           status == EffectiveRoughnessStatus::minimum_at_upper_bound;
  }
};

/// C(β) = Σ_i [(σ_+^th(R_i; β) − σ_+^sim)² / σ_+^sim² + (σ_−^th(R_i; β) − σ_−^sim)² / σ_−^sim²]
/// over the usable runs (§9); the σ_− term is left out where R_i = 0 (or σ_−^sim = 0).
/// Throws std::invalid_argument when no run is usable (σ_+^sim = 0 or not finite).
double roughness_misfit(const std::vector<ShearRunStresses>& runs, double beta,
                        const EffectiveRoughnessOptions& options = {});

/// Minimises C(β) over [−1, 1]: bracketing scan, then NLopt LN_BOBYQA inside the bracket;
/// α from a least-squares parabola through 5 samples of C around β_eff; Δβ = sqrt(C_min/α)
/// (0 when C_min = 0). Throws std::invalid_argument when no run is usable or an input of
/// Lun's theory is outside its range.
EffectiveRoughness fit_effective_roughness(const std::vector<ShearRunStresses>& runs,
                                           const EffectiveRoughnessOptions& options = {});

/// The standard errors of one run's inputs (NaN or 0: that input is taken as exact).
struct ShearRunErrors {
  double T_t = 0, T_r = 0, g0 = 0, mismatch = 0, sigma_plus = 0, sigma_minus = 0;
};

/// The statistical uncertainty of β_eff, propagated from the errors of the measured inputs by a
/// parametric bootstrap: `samples` refits with every run's T_t, T_r, g0, R, σ_+ and σ_− drawn
/// from normal distributions with their standard errors (a fixed seed, so the result is
/// reproducible); the standard deviation of the refitted β_eff. NaN when fewer than 2 refits
/// succeed. `errors` has one entry per run.
double effective_roughness_uncertainty(const std::vector<ShearRunStresses>& runs,
                                       const std::vector<ShearRunErrors>& errors,
                                       std::size_t samples = 200, std::uint64_t seed = 20111);

}  // namespace spinshear::analysis
