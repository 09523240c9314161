#include "spinshear/analysis/kanatani.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace spinshear::analysis {

Eigen::Matrix2d simple_shear_strain_rate(double gamma_dot) {
  Eigen::Matrix2d e = Eigen::Matrix2d::Zero();
  e(1, 0) = 0.5 * gamma_dot;  // E_yx = ∂_(y v_x) = γ̇/2
  e(0, 1) = 0.5 * gamma_dot;  // E_xy
  return e;
}

Eigen::Matrix2d simple_shear_mismatch_tensor(double mismatch) {
  Eigen::Matrix2d r = Eigen::Matrix2d::Zero();
  r(1, 0) = mismatch;   // R_yx = R (§4)
  r(0, 1) = -mismatch;  // R_xy = −R
  return r;
}

// §10: ω̂² = d/(2(d + 2)) E:E + ½ R:R.
double omega_hat_from_invariants(int d, double strain_rate_contraction,
                                 double mismatch_contraction) {
  if (d < 1)
    throw std::invalid_argument("omega_hat: dimension must be >= 1, got " + std::to_string(d));
  if (!(strain_rate_contraction >= 0.0) || !(mismatch_contraction >= 0.0)) {
    throw std::invalid_argument("omega_hat: E:E and R:R are sums of squares and must be >= 0");
  }
  const double dd = static_cast<double>(d);
  return std::sqrt(dd / (2.0 * (dd + 2.0)) * strain_rate_contraction + 0.5 * mismatch_contraction);
}

double omega_hat(const Eigen::MatrixXd& strain_rate, const Eigen::MatrixXd& spin_mismatch) {
  const Eigen::Index d = strain_rate.rows();
  if (d < 1 || strain_rate.cols() != d || spin_mismatch.rows() != d || spin_mismatch.cols() != d) {
    throw std::invalid_argument("omega_hat: E and R must be square tensors of the same dimension");
  }
  const double scale = strain_rate.cwiseAbs().maxCoeff() + spin_mismatch.cwiseAbs().maxCoeff();
  const double tolerance = 1e-12 * scale;
  if ((strain_rate - strain_rate.transpose()).cwiseAbs().maxCoeff() > tolerance) {
    throw std::invalid_argument("omega_hat: the strain rate E must be symmetric");
  }
  if ((spin_mismatch + spin_mismatch.transpose()).cwiseAbs().maxCoeff() > tolerance) {
    throw std::invalid_argument("omega_hat: the spin mismatch R must be antisymmetric");
  }
  // E_ji E_ji and R_ji R_ji are the squared Frobenius norms.
  return omega_hat_from_invariants(static_cast<int>(d), strain_rate.squaredNorm(),
                                   spin_mismatch.squaredNorm());
}

// §10, 2D simple shear: E:E = 2 (γ̇/2)² = γ̇²/2, R:R = 2 R², d/(2(d+2)) = 1/4, so
// ω̂² = γ̇²/8 + R².
double omega_hat(double gamma_dot, double mismatch) {
  return std::sqrt(gamma_dot * gamma_dot / 8.0 + mismatch * mismatch);
}

// §10: Φ_K = (2d)^½ μ p_c ω̂.
double kanatani_dissipation(int d, double friction_coefficient, double contact_pressure,
                            double omega_hat_value) {
  if (d < 1)
    throw std::invalid_argument("kanatani_dissipation: dimension must be >= 1, got " +
                                std::to_string(d));
  return std::sqrt(2.0 * static_cast<double>(d)) * friction_coefficient * contact_pressure *
         omega_hat_value;
}

// §10: Φ̃ = A + B r² is homogeneous of degree 3 in (γ̇, R) once multiplied by γ̇³; Kanatani's
// stresses are σ̃_+ = A + (B/3) r², σ̃_− = (B/3) r.
KanataniStresses kanatani_decomposition(double A, double B, double r) {
  return {A + B / 3.0 * r * r, B / 3.0 * r};
}

KanataniCoefficients kanatani_coefficients(const ConstantPlusSquareFit& dissipation_fit) {
  KanataniCoefficients c;
  c.A_plus = dissipation_fit.A;
  c.A_plus_error = dissipation_fit.A_error;
  c.B_plus = dissipation_fit.B / 3.0;
  c.B_plus_error = dissipation_fit.B_error / 3.0;
  c.A_minus = dissipation_fit.B / 3.0;
  c.A_minus_error = dissipation_fit.B_error / 3.0;
  return c;
}

}  // namespace spinshear::analysis
