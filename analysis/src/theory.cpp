#include "spinshear/analysis/theory.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace spinshear::analysis {

namespace {

[[noreturn]] void reject(const std::string& what) {
  throw std::invalid_argument("Lun theory input: " + what);
}

// 2^d for the integer dimension.
double two_to_the(int d) {
  return std::ldexp(1.0, d);
}

// ρ a (T_t/π)^½, the collisional momentum-flux scale shared by σ^(c) and σ^(c)_[ji] (§9).
double collisional_flux_scale(const LunInputs& in) {
  return in.rho * in.a * std::sqrt(in.T_t / std::numbers::pi);
}

}  // namespace

void validate(const LunInputs& in) {
  if (in.d < 1) reject("dimension d must be >= 1, got " + std::to_string(in.d));
  if (!(in.e >= 0.0 && in.e <= 1.0))
    reject("restitution e must be in [0, 1], got " + std::to_string(in.e));
  if (!(in.beta >= -1.0 && in.beta <= 1.0))
    reject("roughness beta must be in [-1, 1], got " + std::to_string(in.beta));
  if (!(in.K > 0.0 && std::isfinite(in.K)))
    reject("K (I = K m a^2) must be > 0, got " + std::to_string(in.K));
  if (!(in.nu > 0.0 && std::isfinite(in.nu)))
    reject("area fraction nu must be > 0, got " + std::to_string(in.nu));
  if (!(in.g0 > 0.0 && std::isfinite(in.g0)))
    reject("contact value g0 must be > 0, got " + std::to_string(in.g0));
  if (!(in.T_t > 0.0 && std::isfinite(in.T_t)))
    reject("translational temperature T_t must be > 0, got " + std::to_string(in.T_t));
  if (!(in.T_r >= 0.0 && std::isfinite(in.T_r)))
    reject("rotational temperature T_r must be >= 0, got " + std::to_string(in.T_r));
  if (!(in.rho > 0.0 && std::isfinite(in.rho)))
    reject("mass density rho must be > 0, got " + std::to_string(in.rho));
  if (!(in.a > 0.0 && std::isfinite(in.a)))
    reject("radius a must be > 0, got " + std::to_string(in.a));
}

// §9: η1 = (1 + e)/2.
double eta1(double e) {
  return 0.5 * (1.0 + e);
}

// §9: η2 = (1 + β) K / (2 (K + 1)).
double eta2(double beta, double K) {
  return (1.0 + beta) * K / (2.0 * (K + 1.0));
}

// §9: μ_k = [2 (π T_t)^½ ρ a / (ν g0)] · N / D, with
//   N = 2^(−d−1)(d + 2) + (ν g0/4)[6η1² − 4η1 + 2dη1η2 − (d − 2)η2 − 2η2²] − η2² T_r ν g0 / (2 K
//   T_t), D = 2(3 + d)η1 + (d − 1)(d + 3)η2 − 6η1² − 4dη1η2 − (d² − 3)η2² + η2² T_r / (K T_t).
double shear_viscosity_kinetic(const LunInputs& in) {
  validate(in);
  const double d = static_cast<double>(in.d);
  const double h1 = eta1(in.e);
  const double h2 = eta2(in.beta, in.K);
  const double nu_g0 = in.nu * in.g0;
  const double rotational_ratio = in.T_r / (in.K * in.T_t);  // T_r / (K T_t)
  const double numerator =
      std::ldexp(1.0, -in.d - 1) * (d + 2.0) +
      0.25 * nu_g0 *
          (6.0 * h1 * h1 - 4.0 * h1 + 2.0 * d * h1 * h2 - (d - 2.0) * h2 - 2.0 * h2 * h2) -
      0.5 * h2 * h2 * nu_g0 * rotational_ratio;
  const double denominator = 2.0 * (3.0 + d) * h1 + (d - 1.0) * (d + 3.0) * h2 - 6.0 * h1 * h1 -
                             4.0 * d * h1 * h2 - (d * d - 3.0) * h2 * h2 +
                             h2 * h2 * rotational_ratio;
  if (!(denominator > 0.0)) {
    throw std::invalid_argument("Lun theory: the denominator D of mu_k is not positive (D = " +
                                std::to_string(denominator) +
                                "); the inputs are outside the theory's range");
  }
  const double prefactor = 2.0 * std::sqrt(std::numbers::pi * in.T_t) * in.rho * in.a / nu_g0;
  return prefactor * numerator / denominator;
}

// §9: σ^(c)_ji (symmetric traceless) = X_c E_ji, X_c = 2^d/(d+2) g0 ν [(4η1 + dη2) ρ a (T_t/π)^½
// + (2η1 + dη2) μ_k]; as "2 μ_c E_ji" this is μ_c = X_c/2.
double shear_viscosity_collisional(const LunInputs& in) {
  const double mu_k = shear_viscosity_kinetic(in);  // validates
  const double d = static_cast<double>(in.d);
  const double h1 = eta1(in.e);
  const double h2 = eta2(in.beta, in.K);
  const double x_c =
      two_to_the(in.d) / (d + 2.0) * in.g0 * in.nu *
      ((4.0 * h1 + d * h2) * collisional_flux_scale(in) + (2.0 * h1 + d * h2) * mu_k);
  return 0.5 * x_c;
}

// §9: σ^(c)_[ji] = 2^d g0 ν ρ a (T_t/π)^½ η2 R_ji.
double antisymmetric_stress_coefficient(const LunInputs& in) {
  validate(in);
  return two_to_the(in.d) * in.g0 * in.nu * collisional_flux_scale(in) * eta2(in.beta, in.K);
}

// §9: σ^(k)_ji = 2 μ_k E_ji with E_yx = γ̇/2 ⇒ σ_+^(k) = μ_k γ̇.
double sigma_plus_kinetic(const LunInputs& in, double gamma_dot) {
  return shear_viscosity_kinetic(in) * gamma_dot;
}

// §9: σ^(c)_ji = X_c E_ji = 2 μ_c E_ji ⇒ σ_+^(c) = X_c γ̇/2 = μ_c γ̇.
double sigma_plus_collisional(const LunInputs& in, double gamma_dot) {
  return shear_viscosity_collisional(in) * gamma_dot;
}

double sigma_plus(const LunInputs& in, double gamma_dot) {
  return sigma_plus_kinetic(in, gamma_dot) + sigma_plus_collisional(in, gamma_dot);
}

// §9: σ_[yx] = Y R_yx = Y R and σ_− = (σ_yx − σ_xy)/2 = σ_[yx] ⇒ σ_− = Y R.
double sigma_minus(const LunInputs& in, double mismatch) {
  return antisymmetric_stress_coefficient(in) * mismatch;
}

LunStresses lun_simple_shear_stresses(const LunInputs& in, double gamma_dot, double mismatch) {
  LunStresses s;
  s.sigma_plus_kinetic = sigma_plus_kinetic(in, gamma_dot);
  s.sigma_plus_collisional = sigma_plus_collisional(in, gamma_dot);
  s.sigma_plus = s.sigma_plus_kinetic + s.sigma_plus_collisional;
  s.sigma_minus = sigma_minus(in, mismatch);
  return s;
}

// §9: ν = π^(d/2) / Γ((d + 2)/2) a^d n (volume of a d-ball of radius a times n).
double nu_from_number_density(double number_density, int d, double a) {
  if (d < 1)
    throw std::invalid_argument("nu_from_number_density: dimension must be >= 1, got " +
                                std::to_string(d));
  if (!(number_density >= 0.0))
    throw std::invalid_argument("nu_from_number_density: number density must be >= 0");
  if (!(a > 0.0)) throw std::invalid_argument("nu_from_number_density: radius must be > 0");
  const double dd = static_cast<double>(d);
  return std::pow(std::numbers::pi, 0.5 * dd) / std::tgamma(0.5 * (dd + 2.0)) * std::pow(a, dd) *
         number_density;
}

// §9, corrected coefficient: 8/3 − 2√3/π (the seed paper's 8/3 − √3/π drops a factor 2
// of the overlap area; 2 (B3/B2²) = 2 (4/3 − √3/π) for hard disks).
double low_density_contact_slope() {
  return 8.0 / 3.0 - 2.0 * std::numbers::sqrt3 / std::numbers::pi;
}

double low_density_contact_value(double nu) {
  return 1.0 + nu * low_density_contact_slope();
}

double enskog_contact_value(double collisions_per_disk_and_time, double number_density, double T_t,
                            double m, double a) {
  return collisions_per_disk_and_time /
         (number_density * 2.0 * a * std::sqrt(std::numbers::pi * T_t / m));
}

}  // namespace spinshear::analysis
