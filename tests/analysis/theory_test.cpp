// Lun's kinetic theory (physics.md §9) against arithmetic done by hand in the test.
#include "spinshear/analysis/theory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sa = spinshear::analysis;

namespace {

constexpr double kPi = std::numbers::pi;

// ν = 0.5, g0 = 2, T_t = 1e-4, T_r = 5e-5, β = 0, e = 1, K = 1/2, ρ = ν/π, a = 1, d = 2.
sa::LunInputs reference_inputs() {
  sa::LunInputs in;
  in.d = 2;
  in.e = 1.0;
  in.beta = 0.0;
  in.K = 0.5;
  in.nu = 0.5;
  in.g0 = 2.0;
  in.T_t = 1e-4;
  in.T_r = 5e-5;
  in.rho = 0.5 / kPi;
  in.a = 1.0;
  return in;
}

}  // namespace

TEST(LunTheory, EtaCoefficients) {
  EXPECT_DOUBLE_EQ(sa::eta1(1.0), 1.0);
  EXPECT_DOUBLE_EQ(sa::eta1(0.8), 0.9);
  // η2 = (1 + β) K / (2 (K + 1)): β = 0, K = 1/2 → 0.5 / 3 = 1/6.
  EXPECT_DOUBLE_EQ(sa::eta2(0.0, 0.5), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(sa::eta2(-1.0, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(sa::eta2(1.0, 0.5), 1.0 / 3.0);
}

TEST(LunTheory, KineticViscosityByHand) {
  // η1 = 1, η2 = 1/6, ν g0 = 1, T_r/(K T_t) = 5e-5 / (0.5 · 1e-4) = 1.
  // N = 2^-3 · 4 + (1/4)[6 − 4 + 4/6 − 0 − 2/36] − (1/36) · 1 · 1 / 2
  //   = 1/2 + (1/4)(47/18) − 1/72 = 36/72 + 47/72 − 1/72 = 41/36.
  // D = 2·5·1 + 1·5/6 − 6 − 8/6 − 1/36 + 1/36 = 4 − 1/2 = 7/2.
  // prefactor 2 (π T_t)^½ ρ a / (ν g0) = 2 · 0.01 √π · (0.5/π) / 1 = 0.01/√π.
  const double expected_mu_k = 0.01 / std::sqrt(kPi) * (41.0 / 36.0) / 3.5;
  EXPECT_NEAR(sa::shear_viscosity_kinetic(reference_inputs()), expected_mu_k, 1e-15);
  EXPECT_NEAR(expected_mu_k, 0.00183585499, 1e-11);  // the number itself, for a reader
}

TEST(LunTheory, SimpleShearStressesByHand) {
  const double gamma_dot = 1e-3;
  const double mismatch = -2e-4;
  const double mu_k = 0.01 / std::sqrt(kPi) * (41.0 / 36.0) / 3.5;
  // ρ a (T_t/π)^½ = (0.5/π) · 0.01/√π.
  const double flux = 0.5 / kPi * 0.01 / std::sqrt(kPi);
  // X_c = 2²/(2 + 2) · g0 ν · [(4η1 + 2η2) flux + (2η1 + 2η2) μ_k] = 1 · 1 · [(13/3) flux + (7/3)
  // μ_k]; σ^(c)_ji = X_c E_ji with E_yx = γ̇/2 ⇒ σ_+^(c) = X_c γ̇/2.
  const double x_c = (13.0 / 3.0) * flux + (7.0 / 3.0) * mu_k;
  // σ_− = 2² g0 ν flux η2 R = 4 · 1 · flux · (1/6) · R.
  const double expected_sigma_minus = 4.0 * flux / 6.0 * mismatch;

  const sa::LunStresses s = sa::lun_simple_shear_stresses(reference_inputs(), gamma_dot, mismatch);
  EXPECT_NEAR(s.sigma_plus_kinetic, mu_k * gamma_dot, 1e-18);
  EXPECT_NEAR(s.sigma_plus_collisional, x_c * gamma_dot / 2.0, 1e-18);
  EXPECT_NEAR(s.sigma_plus, mu_k * gamma_dot + x_c * gamma_dot / 2.0, 1e-18);
  EXPECT_NEAR(s.sigma_minus, expected_sigma_minus, 1e-20);
  EXPECT_LT(s.sigma_minus, 0.0);  // σ_− has the sign of R (§6: σ_− = −n I τ̃/2, τ̃ > 0 ⇒ R < 0)
  EXPECT_DOUBLE_EQ(sa::sigma_plus(reference_inputs(), gamma_dot), s.sigma_plus);
  EXPECT_DOUBLE_EQ(sa::sigma_minus(reference_inputs(), mismatch), s.sigma_minus);
  EXPECT_NEAR(sa::shear_viscosity_collisional(reference_inputs()), x_c / 2.0, 1e-18);
}

TEST(LunTheory, ElasticSmoothDisksGiveTheEnskogViscosity) {
  // β = −1 (η2 = 0), e = 1: the 2D Enskog shear viscosity of hard disks (Gass 1971),
  // μ/μ0 = 1/g0 + 2ν + (1 + 8/π) ν² g0 with μ0 = (m T/π)^½ / (4a) (m = 1 here: ρ = ν/(π a²)).
  sa::LunInputs in = reference_inputs();
  in.beta = -1.0;
  in.nu = 0.3;
  in.g0 = 1.6;
  in.rho = in.nu / kPi;
  const double mu0 = std::sqrt(in.T_t / kPi) / 4.0;
  const double enskog =
      mu0 * (1.0 / in.g0 + 2.0 * in.nu + (1.0 + 8.0 / kPi) * in.nu * in.nu * in.g0);
  const double total = sa::shear_viscosity_kinetic(in) + sa::shear_viscosity_collisional(in);
  EXPECT_NEAR(total / enskog, 1.0, 1e-13);
}

TEST(LunTheory, SmoothInelasticSpheresGiveLun1984) {
  // d = 3, β = −1: Lun, Savage, Jeffrey & Chepurniy (1984), σ = 2 μ E with
  // μ = ρ_p σ_d T^½ [ (5√π/96) (1 + (8/5)η ν g0)(1 + (8/5)η(3η − 2) ν g0) / (η (2 − η) g0)
  //                   + (8/(5√π)) η ν² g0 ],  η = (1 + e)/2, ρ_p = ρ/ν, σ_d = 2a.
  sa::LunInputs in;
  in.d = 3;
  in.e = 0.8;
  in.beta = -1.0;
  in.nu = 0.35;
  in.g0 = 2.3;
  in.T_t = 2e-4;
  in.T_r = 0.0;
  in.rho = 0.7;
  in.a = 1.0;
  const double eta = 0.9;
  const double rho_p = in.rho / in.nu;
  const double nug = in.nu * in.g0;
  const double lun1984 =
      rho_p * 2.0 * std::sqrt(in.T_t) *
      (5.0 * std::sqrt(kPi) / 96.0 * (1.0 + 1.6 * eta * nug) *
           (1.0 + 1.6 * eta * (3.0 * eta - 2.0) * nug) / (eta * (2.0 - eta) * in.g0) +
       8.0 / (5.0 * std::sqrt(kPi)) * eta * in.nu * nug);
  const double total = sa::shear_viscosity_kinetic(in) + sa::shear_viscosity_collisional(in);
  EXPECT_NEAR(total / lun1984, 1.0, 1e-13);
}

TEST(LunTheory, SigmaMinusIsProportionalToMismatchAndRoughness) {
  sa::LunInputs in = reference_inputs();
  in.beta = -1.0;  // smooth: no torque transfer
  EXPECT_EQ(sa::sigma_minus(in, -3e-4), 0.0);
  in.beta = 1.0;  // perfectly rough: η2 = 1/3, twice the β = 0 value
  EXPECT_NEAR(sa::sigma_minus(in, -3e-4), 2.0 * sa::sigma_minus(reference_inputs(), -3e-4), 1e-20);
  EXPECT_NEAR(sa::sigma_minus(reference_inputs(), -6e-4),
              2.0 * sa::sigma_minus(reference_inputs(), -3e-4), 1e-20);
}

TEST(LunTheory, RejectsInputsOutsideTheTheory) {
  sa::LunInputs in = reference_inputs();
  in.beta = 1.5;
  EXPECT_THROW(sa::shear_viscosity_kinetic(in), std::invalid_argument);
  in = reference_inputs();
  in.T_t = 0.0;
  EXPECT_THROW(sa::sigma_plus(in, 1e-3), std::invalid_argument);
  in = reference_inputs();
  in.g0 = -1.0;
  EXPECT_THROW(sa::sigma_minus(in, 1e-4), std::invalid_argument);
  in = reference_inputs();
  in.e = 1.2;
  EXPECT_THROW(sa::validate(in), std::invalid_argument);
}

TEST(LunTheory, VolumeFractionFromNumberDensity) {
  // ν = π^(d/2)/Γ((d+2)/2) a^d n: d = 2 → π a² n, d = 3 → (4/3) π a³ n, d = 1 → 2 a n.
  EXPECT_NEAR(sa::nu_from_number_density(0.2, 2, 1.0), kPi * 0.2, 1e-15);
  EXPECT_NEAR(sa::nu_from_number_density(0.1, 2, 1.5), kPi * 2.25 * 0.1, 1e-15);
  EXPECT_NEAR(sa::nu_from_number_density(0.1, 3, 2.0), 4.0 / 3.0 * kPi * 8.0 * 0.1, 1e-14);
  EXPECT_NEAR(sa::nu_from_number_density(0.1, 1, 1.0), 0.2, 1e-15);
}

TEST(LunTheory, LowDensityContactValueUsesTheCorrectedCoefficient) {
  // 8/3 − 2√3/π = 2.666666667 − 2 · 1.732050808 / 3.141592654 = 2.666666667 − 1.102657791
  // = 1.564008876.
  EXPECT_NEAR(sa::low_density_contact_slope(), 1.564008876, 1e-9);
  EXPECT_NEAR(sa::low_density_contact_value(0.1), 1.1564008876, 1e-9);
  // Independent checks: hard-disk virials give 2 (B3/B2²) = 2 (4/3 − √3/π), and Henderson's
  // equation of state g0 = (1 − 7ν/16)/(1 − ν)² has slope 2 − 7/16 = 1.5625 at ν → 0.
  EXPECT_NEAR(sa::low_density_contact_slope(), 2.0 * (4.0 / 3.0 - std::sqrt(3.0) / kPi), 1e-15);
  EXPECT_NEAR(sa::low_density_contact_slope(), 1.5625, 2e-3);
  // The seed paper's 8/3 − √3/π = 2.1153 misses Henderson's slope by far.
  EXPECT_GT(std::abs(8.0 / 3.0 - std::sqrt(3.0) / kPi - 1.5625), 0.5);
}
