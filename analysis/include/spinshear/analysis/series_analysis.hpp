#pragma once
// Everything the study derives from one series (one state but for γ̇ and τ̃) (physics.md §8–10): the
// pooled collision statistics and β̄, the effective roughness β_eff ± Δβ, the fits Φ̃ = A + B r², σ̃_+
// = A_+ + B_+ r², σ̃_− = A_− r and Kanatani's A, B/3, B/3 beside them.
#include <optional>
#include <string>
#include <vector>

#include "spinshear/analysis/collision_statistics.hpp"
#include "spinshear/analysis/effective_roughness.hpp"
#include "spinshear/analysis/fits.hpp"
#include "spinshear/analysis/kanatani.hpp"
#include "spinshear/analysis/run_points.hpp"

namespace spinshear::analysis {

struct SeriesAnalysis {
  double nu_requested = 0, nu = 0, mu = 0;  ///< ν: mean realised ν of the points
  double restitution = 1.0;                 ///< e of the series
  State state;                              ///< the series' state parameters (Series::state)
  /// The runs columns beyond ν and μ that name the series in notes, legends and table keys: the
  /// state parameters whose values differ between the study's series, and e when it is not 1
  /// (make_study sets them).
  std::vector<std::string> named;
  std::vector<const RunPoint*> points;   ///< all points of the series
  std::vector<const RunPoint*> sheared;  ///< γ̇ > 0: the points of the stress fits

  /// §8 pooled over every run of the series that recorded collisions.
  std::optional<ImpactAngleStatistics> angles;
  std::vector<std::string> collision_run_ids;

  /// §9 over the sheared points with T_t, T_r, g0; R_i = 0 for the points without torque.
  std::optional<EffectiveRoughness> roughness;
  std::string roughness_note;  ///< why it is missing, when it is

  /// §10 weighted least squares of the Bagnold values against r = R/γ̇ over the sheared points.
  std::optional<ConstantPlusSquareFit> dissipation;  ///< Φ̃ = A + B r²
  std::optional<ConstantPlusSquareFit> sigma_plus;   ///< σ̃_+ = A_+ + B_+ r²
  std::optional<ProportionalFit> sigma_minus;        ///< σ̃_− = A_− r
  std::optional<KanataniCoefficients> kanatani;      ///< A, B/3, B/3 from the Φ̃ fit
  std::string fit_note;                              ///< fits left out and why

  std::vector<std::string> run_ids() const;
  double r_min() const;  ///< smallest measured r over the sheared points (NaN without)
  double r_max() const;
};

/// The measured points of the fits: x = r = R/γ̇ (its error not used), value ± error of the
/// Bagnold-normalised `observable` ("Phi", "sigma_plus", "sigma_minus").
std::vector<MeasuredPoint> bagnold_points(const std::vector<const RunPoint*>& points,
                                          std::string_view observable);

/// The effective-roughness inputs of the sheared points that have Lun's inputs. Points without
/// torque count as R = 0 (they are left out of the σ_− term, §9). `left_out` counts the others;
/// `errors` receives the standard errors of each input run (for β_eff's uncertainty).
std::vector<ShearRunStresses> roughness_inputs(const std::vector<const RunPoint*>& points,
                                               std::size_t* left_out = nullptr,
                                               std::vector<ShearRunErrors>* errors = nullptr);

SeriesAnalysis analyse_series(const Series& series);

/// A state value as names show it: a real to 6 significant digits, a name as it is.
std::string state_value_text(const schema::ParameterValue& value);
/// How a series is named: ν, μ and its named state parameters, "nu = 0.7, mu = 0.5, e = 0.9" in
/// text, "ν = 0.7, μ = 0.5, e = 0.9" in a picture (a parameter's symbol, in text when it is
/// plain ASCII, else its name: "dt = 0.02").
std::string series_name(const SeriesAnalysis& a, bool picture);

}  // namespace spinshear::analysis
