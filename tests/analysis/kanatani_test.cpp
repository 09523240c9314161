// Kanatani's dissipation function and decomposition (physics.md §10).
#include "spinshear/analysis/kanatani.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sa = spinshear::analysis;

TEST(Kanatani, OmegaHatInTwoDimensionsByHand) {
  // γ̇ = 1e-3, R = −3e-4: γ̇²/8 = 1.25e-7, R² = 9e-8, ω̂ = √(2.15e-7).
  EXPECT_NEAR(sa::omega_hat(1e-3, -3e-4), std::sqrt(2.15e-7), 1e-18);
  EXPECT_NEAR(sa::omega_hat(1e-3, 0.0), 1e-3 / std::sqrt(8.0), 1e-18);
}

TEST(Kanatani, GeneralFormReducesToTwoDimensionalSimpleShear) {
  // E:E = 2 (γ̇/2)² = γ̇²/2 and R:R = 2 R²; d/(2(d+2)) = 1/4 for d = 2.
  const double gamma_dot = 2e-3;
  const double mismatch = -7e-4;
  const Eigen::Matrix2d e = sa::simple_shear_strain_rate(gamma_dot);
  const Eigen::Matrix2d r = sa::simple_shear_mismatch_tensor(mismatch);
  EXPECT_DOUBLE_EQ(e(1, 0), gamma_dot / 2.0);
  EXPECT_DOUBLE_EQ(e(0, 1), gamma_dot / 2.0);
  EXPECT_DOUBLE_EQ(r(1, 0), mismatch);
  EXPECT_DOUBLE_EQ(r(0, 1), -mismatch);
  EXPECT_NEAR(e.squaredNorm(), gamma_dot * gamma_dot / 2.0, 1e-20);
  EXPECT_NEAR(r.squaredNorm(), 2.0 * mismatch * mismatch, 1e-20);
  const double general = sa::omega_hat(Eigen::MatrixXd(e), Eigen::MatrixXd(r));
  EXPECT_NEAR(general, std::sqrt(gamma_dot * gamma_dot / 8.0 + mismatch * mismatch), 1e-17);
  EXPECT_NEAR(general, sa::omega_hat(gamma_dot, mismatch), 1e-17);
  EXPECT_NEAR(
      sa::omega_hat_from_invariants(2, gamma_dot * gamma_dot / 2.0, 2.0 * mismatch * mismatch),
      general, 1e-17);
}

TEST(Kanatani, GeneralFormInThreeDimensionsByHand) {
  // E_xy = E_yx = 0.3, R_yx = 0.2: E:E = 0.18, (3/10) · 0.18 = 0.054; R:R = 0.08, ½ · 0.08 = 0.04.
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(3, 3);
  e(0, 1) = e(1, 0) = 0.3;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(3, 3);
  r(1, 0) = 0.2;
  r(0, 1) = -0.2;
  EXPECT_NEAR(sa::omega_hat(e, r), std::sqrt(0.094), 1e-15);
}

TEST(Kanatani, OmegaHatRejectsTensorsOfTheWrongSymmetry) {
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(2, 2);
  e(1, 0) = 1.0;  // not symmetric
  EXPECT_THROW(sa::omega_hat(e, Eigen::MatrixXd::Zero(2, 2)), std::invalid_argument);
  Eigen::MatrixXd r = Eigen::MatrixXd::Identity(2, 2);  // not antisymmetric
  EXPECT_THROW(sa::omega_hat(Eigen::MatrixXd::Zero(2, 2), r), std::invalid_argument);
  EXPECT_THROW(sa::omega_hat(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 3)),
               std::invalid_argument);
}

TEST(Kanatani, DissipationByHand) {
  // Φ_K = √(2d) μ p_c ω̂: d = 2 → 2 · 0.3 · 0.05 · 4e-4 = 1.2e-5.
  EXPECT_NEAR(sa::kanatani_dissipation(2, 0.3, 0.05, 4e-4), 1.2e-5, 1e-19);
  EXPECT_NEAR(sa::kanatani_dissipation(3, 0.5, 2.0, 1.0), std::sqrt(6.0), 1e-15);
}

TEST(Kanatani, DecompositionReproducesTheDissipation) {
  // σ̃_+ = A + (B/3) r², σ̃_− = (B/3) r; then σ̃_+ + 2 σ̃_− r = A + B r² = Φ̃ (§6: Φ = σ_+ γ̇ + 2 σ_− R).
  const double A = 2.5, B = 6.0, r = -0.4;
  const sa::KanataniStresses s = sa::kanatani_decomposition(A, B, r);
  EXPECT_NEAR(s.sigma_plus, 2.5 + 2.0 * 0.16, 1e-15);
  EXPECT_NEAR(s.sigma_minus, 2.0 * -0.4, 1e-15);
  EXPECT_NEAR(s.sigma_plus + 2.0 * s.sigma_minus * r, A + B * r * r, 1e-14);
}

TEST(Kanatani, CoefficientsFromADissipationFit) {
  sa::ConstantPlusSquareFit dissipation;
  dissipation.A = 1.5;
  dissipation.A_error = 0.1;
  dissipation.B = 0.9;
  dissipation.B_error = 0.3;
  const sa::KanataniCoefficients c = sa::kanatani_coefficients(dissipation);
  EXPECT_DOUBLE_EQ(c.A_plus, 1.5);
  EXPECT_DOUBLE_EQ(c.A_plus_error, 0.1);
  EXPECT_DOUBLE_EQ(c.B_plus, 0.3);
  EXPECT_DOUBLE_EQ(c.B_plus_error, 0.1);
  EXPECT_DOUBLE_EQ(c.A_minus, 0.3);
  EXPECT_DOUBLE_EQ(c.A_minus_error, 0.1);
}

TEST(Kanatani, DissipationIsCoulombFrictionAtTheAffineSlipOfIsotropicContacts) {
  // What Φ_K contains (the note of figure 7): M contacts of equal normal force f_n at directions
  // θ_k = 2πk/M, each sliding at |f| = μ f_n with the slip of the mean fields alone (§2:
  // ξ_t = [(c_i − c_j) + a(ω_i + ω_j) t]·t with c = γ̇ y x̂ and ω = R − γ̇/2, §4). Then p_c =
  // Σ f_n a / A and Φ_K = μ (Σ f_n / A) · rms(ξ_t): no fluctuation of velocity or spin enters.
  const double a = 1.0, gamma_dot = 1e-3, mismatch = -6e-4, mu = 0.3, f_n = 2e-4, area = 50.0;
  const int m = 360;
  double sum_square_slip = 0.0;
  for (int k = 0; k < m; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / m;
    const Eigen::Vector2d normal(std::cos(theta), std::sin(theta));  // from i to j
    const Eigen::Vector2d tangent(-normal.y(), normal.x());
    const Eigen::Vector2d relative(gamma_dot * (-2.0 * a * normal.y()), 0.0);  // c_i − c_j
    const double spin = mismatch - gamma_dot / 2.0;
    const double slip = (relative + a * 2.0 * spin * tangent).dot(tangent);
    sum_square_slip += slip * slip;
  }
  const double rms_slip = std::sqrt(sum_square_slip / m);
  EXPECT_NEAR(rms_slip, 2.0 * a * sa::omega_hat(gamma_dot, mismatch), 1e-15);
  const double p_c = m * f_n * a / area;
  EXPECT_NEAR(sa::kanatani_dissipation(2, mu, p_c, sa::omega_hat(gamma_dot, mismatch)),
              mu * m * f_n / area * rms_slip, 1e-18);
}
