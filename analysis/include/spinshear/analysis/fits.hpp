#pragma once
// Weighted linear least squares (GSL gsl_multifit_wlinear) and the fits of the study:
// Φ̃ = A + B r², σ̃_+ = A_+ + B_+ r², σ̃_− = A_− r (physics.md §10, figures 7 and 8),
// and the straight line used for the contact value g0 (§6).
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace spinshear::analysis {

/// One measured point: abscissa x, value and its error bar (one standard error).
/// An error that is zero, negative or not finite counts as missing.
struct MeasuredPoint {
  double x = 0.0;
  double value = 0.0;
  double error = 0.0;
};

/// How the reported parameter errors are scaled.
enum class ErrorScaling {
  none,  ///< errors from the covariance (X^T W X)^-1: the error bars are taken as true
  reduced_chi_squared  ///< covariance multiplied by χ²/dof (error bars known only up to a factor)
};

/// Result of a linear least-squares fit value ≈ Σ_k c_k f_k(x).
struct LinearFit {
  std::vector<double> coefficients;
  std::vector<double> standard_errors;
  std::vector<double> covariance;  ///< row-major p × p, after any scaling
  /// Σ ((value − model)/error)² when weighted; Σ (value − model)² when unweighted.
  double chi_squared = 0.0;
  std::size_t degrees_of_freedom = 0;  ///< points − parameters
  /// False when some error bar was zero or missing and the fit fell back to equal weights.
  bool weighted = true;
  /// True when the covariance was multiplied by χ²/dof (requested, or forced by the
  /// unweighted fallback, whose residual scatter is the only error estimate).
  bool errors_scaled = false;
  /// Human-readable remarks: fallbacks and why an error could not be estimated.
  std::string note;

  double reduced_chi_squared() const;
  double covariance_at(std::size_t i, std::size_t j) const;
};

using BasisFunction = std::function<double(double)>;

/// Fits value ≈ Σ_k c_k basis[k](x) by weighted least squares with weights 1/error².
/// If any error is missing, all points get equal weight, the covariance is scaled by the
/// residual variance χ²/dof and `weighted == false`, with the reason in `note`.
/// With zero degrees of freedom, errors that need χ²/dof are NaN (explained in `note`).
/// Throws std::invalid_argument for fewer points than parameters, non-finite values or a
/// rank-deficient design (e.g. all x equal in a straight-line fit).
LinearFit fit_linear_model(const std::vector<MeasuredPoint>& points,
                           const std::vector<BasisFunction>& basis,
                           ErrorScaling scaling = ErrorScaling::none);

/// value ≈ A + B x².
struct ConstantPlusSquareFit {
  double A = 0.0, A_error = 0.0;
  double B = 0.0, B_error = 0.0;
  LinearFit fit;
};
ConstantPlusSquareFit fit_constant_plus_square(const std::vector<MeasuredPoint>& points,
                                               ErrorScaling scaling = ErrorScaling::none);

/// value ≈ slope · x (one parameter, through the origin).
struct ProportionalFit {
  double slope = 0.0, slope_error = 0.0;
  LinearFit fit;
};
ProportionalFit fit_proportional(const std::vector<MeasuredPoint>& points,
                                 ErrorScaling scaling = ErrorScaling::none);

/// value ≈ intercept + slope · x.
struct StraightLineFit {
  double intercept = 0.0, intercept_error = 0.0;
  double slope = 0.0, slope_error = 0.0;
  LinearFit fit;
};
StraightLineFit fit_straight_line(const std::vector<MeasuredPoint>& points,
                                  ErrorScaling scaling = ErrorScaling::none);

/// §10: Bagnold dissipation Φ̃(r) ≈ A + B r², points x = r = R/γ̇, value = Φ̃.
ConstantPlusSquareFit fit_dissipation_vs_mismatch(
    const std::vector<MeasuredPoint>& dissipation_points,
    ErrorScaling scaling = ErrorScaling::none);
/// §10: direct fit σ̃_+(r) ≈ A_+ + B_+ r² (A = A_+, B = B_+ in the result).
ConstantPlusSquareFit fit_sigma_plus_vs_mismatch(
    const std::vector<MeasuredPoint>& sigma_plus_points, ErrorScaling scaling = ErrorScaling::none);
/// §10: direct fit σ̃_−(r) ≈ A_− r (slope = A_− in the result).
ProportionalFit fit_sigma_minus_vs_mismatch(const std::vector<MeasuredPoint>& sigma_minus_points,
                                            ErrorScaling scaling = ErrorScaling::none);

}  // namespace spinshear::analysis
