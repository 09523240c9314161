#pragma once
// Kanatani's dissipation-function theory (Int. J. Eng. Sci. 17, 419, 1979), physics.md §10.
#include <Eigen/Dense>

#include "spinshear/analysis/fits.hpp"

namespace spinshear::analysis {

/// Strain-rate tensor of 2D simple shear v_x = γ̇ y: E_yx = E_xy = γ̇/2 (x = 0, y = 1).
Eigen::Matrix2d simple_shear_strain_rate(double gamma_dot);
/// Spin-mismatch tensor of §4 in 2D: antisymmetric with R_yx = R, R_xy = −R.
Eigen::Matrix2d simple_shear_mismatch_tensor(double mismatch);

/// ω̂ = [d/(2(d + 2)) E_ji E_ji + ½ R_ji R_ji]^½ (§10, no spin gradients), d = E.rows().
/// E must be square and symmetric, R square and antisymmetric, of the same size.
double omega_hat(const Eigen::MatrixXd& strain_rate, const Eigen::MatrixXd& spin_mismatch);
/// The same from the invariants E:E = E_ji E_ji and R:R = R_ji R_ji.
double omega_hat_from_invariants(int d, double strain_rate_contraction,
                                 double mismatch_contraction);
/// 2D simple shear: ω̂ = (γ̇²/8 + R²)^½ (§10).
double omega_hat(double gamma_dot, double mismatch);

/// Φ_K = (2d)^½ μ p_c ω̂ with p_c the measured contact pressure (§10).
double kanatani_dissipation(int d, double friction_coefficient, double contact_pressure,
                            double omega_hat_value);

/// Bagnold stresses from Kanatani's decomposition of Φ̃ = A + B r² (§10):
/// σ̃_+ = A + (B/3) r², σ̃_− = (B/3) r (so that σ̃_+ + 2 σ̃_− r = Φ̃).
struct KanataniStresses {
  double sigma_plus = 0.0;
  double sigma_minus = 0.0;
};
KanataniStresses kanatani_decomposition(double A, double B, double r);

/// The coefficients of the direct fits (σ̃_+ = A_+ + B_+ r², σ̃_− = A_− r) that Kanatani's
/// decomposition predicts from a fit of Φ̃ = A + B r²: A_+ = A, B_+ = B/3, A_− = B/3,
/// with their errors propagated from the Φ̃ fit (figure 8's coefficient table).
struct KanataniCoefficients {
  double A_plus = 0.0, A_plus_error = 0.0;
  double B_plus = 0.0, B_plus_error = 0.0;
  double A_minus = 0.0, A_minus_error = 0.0;
};
KanataniCoefficients kanatani_coefficients(const ConstantPlusSquareFit& dissipation_fit);

}  // namespace spinshear::analysis
