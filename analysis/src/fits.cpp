#include "spinshear/analysis/fits.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_vector.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace spinshear::analysis {

namespace {

struct MatrixDeleter {
  void operator()(gsl_matrix* m) const { gsl_matrix_free(m); }
};
struct VectorDeleter {
  void operator()(gsl_vector* v) const { gsl_vector_free(v); }
};
struct WorkspaceDeleter {
  void operator()(gsl_multifit_linear_workspace* w) const { gsl_multifit_linear_free(w); }
};
using Matrix = std::unique_ptr<gsl_matrix, MatrixDeleter>;
using Vector = std::unique_ptr<gsl_vector, VectorDeleter>;
using Workspace = std::unique_ptr<gsl_multifit_linear_workspace, WorkspaceDeleter>;

// GSL's default handler aborts the process; report its errors as exceptions instead.
class GslErrorsAsReturnCodes {
 public:
  GslErrorsAsReturnCodes() : previous_(gsl_set_error_handler_off()) {}
  ~GslErrorsAsReturnCodes() { gsl_set_error_handler(previous_); }
  GslErrorsAsReturnCodes(const GslErrorsAsReturnCodes&) = delete;
  GslErrorsAsReturnCodes& operator=(const GslErrorsAsReturnCodes&) = delete;

 private:
  gsl_error_handler_t* previous_;
};

bool error_bar_present(double error) {
  return std::isfinite(error) && error > 0.0;
}

void append_note(std::string& note, const std::string& text) {
  if (!note.empty()) note += "; ";
  note += text;
}

// Relative singular-value cut below which the design counts as rank deficient.
constexpr double kRankTolerance = 1e-12;

}  // namespace

double LinearFit::reduced_chi_squared() const {
  if (degrees_of_freedom == 0) return std::numeric_limits<double>::quiet_NaN();
  return chi_squared / static_cast<double>(degrees_of_freedom);
}

double LinearFit::covariance_at(std::size_t i, std::size_t j) const {
  const std::size_t p = coefficients.size();
  if (i >= p || j >= p)
    throw std::out_of_range("LinearFit::covariance_at: index outside the parameter count");
  return covariance[i * p + j];
}

LinearFit fit_linear_model(const std::vector<MeasuredPoint>& points,
                           const std::vector<BasisFunction>& basis, ErrorScaling scaling) {
  const std::size_t n = points.size();
  const std::size_t p = basis.size();
  if (p == 0)
    throw std::invalid_argument("fit_linear_model: at least one basis function is needed");
  if (n < p) {
    throw std::invalid_argument("fit_linear_model: " + std::to_string(n) +
                                " points cannot determine " + std::to_string(p) + " parameters");
  }
  bool all_errors_present = true;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].value)) {
      throw std::invalid_argument("fit_linear_model: point " + std::to_string(i) +
                                  " has a non-finite x or value");
    }
    if (!error_bar_present(points[i].error)) all_errors_present = false;
  }

  LinearFit result;
  result.weighted = all_errors_present;
  result.degrees_of_freedom = n - p;
  if (!all_errors_present) {
    append_note(
        result.note,
        "some error bars are zero or missing: unweighted fit, errors from the residual scatter");
  }

  const GslErrorsAsReturnCodes gsl_errors;
  Matrix design(gsl_matrix_alloc(n, p));
  Vector weights(gsl_vector_alloc(n));
  Vector values(gsl_vector_alloc(n));
  Vector coefficients(gsl_vector_alloc(p));
  Matrix covariance(gsl_matrix_alloc(p, p));
  Workspace workspace(gsl_multifit_linear_alloc(n, p));
  if (!design || !weights || !values || !coefficients || !covariance || !workspace)
    throw std::bad_alloc();

  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < p; ++k) {
      const double f = basis[k](points[i].x);
      if (!std::isfinite(f)) {
        throw std::invalid_argument("fit_linear_model: basis function " + std::to_string(k) +
                                    " is not finite at point " + std::to_string(i));
      }
      gsl_matrix_set(design.get(), i, k, f);
    }
    // Weights 1/err² (gsl_multifit_wlinear then gives cov = (X^T W X)^-1, unscaled).
    const double w = all_errors_present ? 1.0 / (points[i].error * points[i].error) : 1.0;
    gsl_vector_set(weights.get(), i, w);
    gsl_vector_set(values.get(), i, points[i].value);
  }

  double chi_squared = 0.0;
  std::size_t rank = 0;
  const int status = gsl_multifit_wlinear_tsvd(design.get(), weights.get(), values.get(),
                                               kRankTolerance, coefficients.get(), covariance.get(),
                                               &chi_squared, &rank, workspace.get());
  if (status != GSL_SUCCESS) {
    throw std::runtime_error(std::string("fit_linear_model: GSL least squares failed: ") +
                             gsl_strerror(status));
  }
  if (rank < p) {
    throw std::invalid_argument("fit_linear_model: the design is rank deficient (rank " +
                                std::to_string(rank) + " < " + std::to_string(p) +
                                " parameters); the x values do not separate the basis");
  }
  result.chi_squared = chi_squared;

  // Scale factor of the covariance: χ²/dof when requested, or always when unweighted
  // (unit weights give (X^T X)^-1, which needs the residual variance to become a covariance).
  double scale = 1.0;
  const bool wants_scaling = scaling == ErrorScaling::reduced_chi_squared || !all_errors_present;
  if (wants_scaling) {
    if (result.degrees_of_freedom == 0) {
      if (all_errors_present) {
        append_note(result.note, "no degrees of freedom: errors left unscaled");
      } else {
        append_note(result.note, "no degrees of freedom: errors cannot be estimated (NaN)");
        scale = std::numeric_limits<double>::quiet_NaN();
      }
    } else {
      scale = chi_squared / static_cast<double>(result.degrees_of_freedom);
      result.errors_scaled = true;
    }
  }

  result.coefficients.resize(p);
  result.standard_errors.resize(p);
  result.covariance.resize(p * p);
  for (std::size_t k = 0; k < p; ++k) {
    result.coefficients[k] = gsl_vector_get(coefficients.get(), k);
    for (std::size_t l = 0; l < p; ++l)
      result.covariance[k * p + l] = scale * gsl_matrix_get(covariance.get(), k, l);
    result.standard_errors[k] = std::sqrt(result.covariance[k * p + k]);
  }
  return result;
}

ConstantPlusSquareFit fit_constant_plus_square(const std::vector<MeasuredPoint>& points,
                                               ErrorScaling scaling) {
  ConstantPlusSquareFit out;
  out.fit = fit_linear_model(points, {[](double) { return 1.0; }, [](double x) { return x * x; }},
                             scaling);
  out.A = out.fit.coefficients[0];
  out.A_error = out.fit.standard_errors[0];
  out.B = out.fit.coefficients[1];
  out.B_error = out.fit.standard_errors[1];
  return out;
}

ProportionalFit fit_proportional(const std::vector<MeasuredPoint>& points, ErrorScaling scaling) {
  ProportionalFit out;
  out.fit = fit_linear_model(points, {[](double x) { return x; }}, scaling);
  out.slope = out.fit.coefficients[0];
  out.slope_error = out.fit.standard_errors[0];
  return out;
}

StraightLineFit fit_straight_line(const std::vector<MeasuredPoint>& points, ErrorScaling scaling) {
  StraightLineFit out;
  out.fit =
      fit_linear_model(points, {[](double) { return 1.0; }, [](double x) { return x; }}, scaling);
  out.intercept = out.fit.coefficients[0];
  out.intercept_error = out.fit.standard_errors[0];
  out.slope = out.fit.coefficients[1];
  out.slope_error = out.fit.standard_errors[1];
  return out;
}

// §10: Φ̃ = A + B r².
ConstantPlusSquareFit fit_dissipation_vs_mismatch(
    const std::vector<MeasuredPoint>& dissipation_points, ErrorScaling scaling) {
  return fit_constant_plus_square(dissipation_points, scaling);
}

// §10: σ̃_+ = A_+ + B_+ r².
ConstantPlusSquareFit fit_sigma_plus_vs_mismatch(
    const std::vector<MeasuredPoint>& sigma_plus_points, ErrorScaling scaling) {
  return fit_constant_plus_square(sigma_plus_points, scaling);
}

// §10: σ̃_− = A_− r.
ProportionalFit fit_sigma_minus_vs_mismatch(const std::vector<MeasuredPoint>& sigma_minus_points,
                                            ErrorScaling scaling) {
  return fit_proportional(sigma_minus_points, scaling);
}

}  // namespace spinshear::analysis
