#pragma once
// Lun's kinetic theory of rough inelastic spheres (J. Fluid Mech. 233, 539, 1991),
// generalised to d dimensions, as fixed by physics.md §9. Pure functions; every input
// is a measured quantity of the same run (T_t, T_r, g0, ν) except the roughness β.
//
// From tensors to the scalars the study reports (physics.md §6, §9).
// Coordinates x = 0, y = 1; simple shear v_x = γ̇ y, so the strain rate E has
// E_yx = E_xy = γ̇/2 and is traceless; the spin mismatch R_ji is antisymmetric with
// R_yx = R, R_xy = −R. The scalars are σ_+ = (σ_yx + σ_xy)/2, σ_− = (σ_yx − σ_xy)/2.
//  * A symmetric traceless stress term σ_ji = X E_ji contributes σ_yx = σ_xy = X γ̇/2 and
//    hence σ_+ = X γ̇/2, σ_− = 0. Written as "2 μ E_ji" it gives σ_+ = μ γ̇.
//  * An antisymmetric term σ_[ji] = Y R_ji contributes σ_yx = Y R, σ_xy = −Y R and hence
//    σ_+ = 0, σ_− = Y R.
// Applied to §9:
//  * kinetic:      σ^(k)_ji = 2 μ_k E_ji                        ⇒ σ_+^(k) = μ_k γ̇;
//  * collisional:  σ^(c)_ji = X_c E_ji, X_c = 2^d/(d+2) g0 ν [(4η1 + dη2) ρ a (T_t/π)^½
//                                         + (2η1 + dη2) μ_k]  ⇒ σ_+^(c) = X_c γ̇/2
//    (§9 writes this term WITHOUT the factor 2, so the collisional shear viscosity is
//    μ_c = X_c/2; this is what reproduces Lun et al. 1984 in d = 3 and the Enskog
//    viscosity of elastic smooth disks in d = 2, see tests/analysis/theory_test.cpp);
//  * antisymmetric: σ^(c)_[ji] = 2^d g0 ν ρ a (T_t/π)^½ η2 R_ji  ⇒ σ_− = 2^d g0 ν ρ a (T_t/π)^½ η2
//  R
//    (σ_− has the sign of R: a clockwise torque τ̃ > 0 gives R < 0 and σ_− = −n I τ̃/2 < 0).

namespace spinshear::analysis {

/// Inputs of Lun's theory for one run (physics.md §9). All in reduced units (§1).
struct LunInputs {
  int d = 2;          ///< spatial dimension
  double e = 1.0;     ///< normal coefficient of restitution, in [0, 1]
  double beta = 0.0;  ///< roughness (tangential restitution), in [−1, 1]
  double K = 0.5;     ///< I = K m a² (uniform disks: 1/2)
  double nu = 0.0;    ///< area (volume) fraction, > 0
  double g0 = 1.0;    ///< contact value of the pair distribution, > 0
  double T_t = 0.0;   ///< translational temperature per degree of freedom, ⟨C·C⟩/d, > 0
  double T_r = 0.0;   ///< rotational temperature, (I/m)⟨W²⟩ in 2D, ≥ 0
  double rho = 0.0;   ///< mass density m n, > 0
  double a = 1.0;     ///< particle radius, > 0
};

/// Throws std::invalid_argument naming the first input outside its physical range.
void validate(const LunInputs& inputs);

/// η1 = (1 + e)/2 (§9).
double eta1(double e);
/// η2 = (1 + β) K / (2 (K + 1)) (§9).
double eta2(double beta, double K);

/// Kinetic shear viscosity μ_k = [2 (π T_t)^½ ρ a / (ν g0)] · N / D (§9).
double shear_viscosity_kinetic(const LunInputs& inputs);
/// Collisional shear viscosity μ_c = X_c / 2, so that σ^(c)_ji (sym. traceless) = 2 μ_c E_ji (§9).
double shear_viscosity_collisional(const LunInputs& inputs);
/// Coefficient Y of σ^(c)_[ji] = Y R_ji: Y = 2^d g0 ν ρ a (T_t/π)^½ η2 (§9).
double antisymmetric_stress_coefficient(const LunInputs& inputs);

/// σ_+^(k) = μ_k γ̇ for simple shear (§9).
double sigma_plus_kinetic(const LunInputs& inputs, double gamma_dot);
/// σ_+^(c) = X_c γ̇ / 2 for simple shear (§9, see the header comment).
double sigma_plus_collisional(const LunInputs& inputs, double gamma_dot);
/// σ_+ = σ_+^(k) + σ_+^(c).
double sigma_plus(const LunInputs& inputs, double gamma_dot);
/// σ_− = 2^d g0 ν ρ a (T_t/π)^½ η2 R (§9; only the contact stress has an antisymmetric part).
double sigma_minus(const LunInputs& inputs, double mismatch);

/// All of Lun's simple-shear stresses at once.
struct LunStresses {
  double sigma_plus_kinetic = 0.0;
  double sigma_plus_collisional = 0.0;
  double sigma_plus = 0.0;
  double sigma_minus = 0.0;
};
LunStresses lun_simple_shear_stresses(const LunInputs& inputs, double gamma_dot, double mismatch);

/// ν = π^(d/2) / Γ((d + 2)/2) a^d n (§9); d = 2 gives π a² n.
double nu_from_number_density(double number_density, int d = 2, double a = 1.0);

/// Slope of the low-density contact value of elastic frictionless disks,
/// 8/3 − 2√3/π ≈ 1.5640 (§9). The seed paper prints 8/3 − √3/π; the overlap-area
/// calculation (third virial coefficient of hard disks, B3/B2² = 4/3 − √3/π, with
/// p/(n T) = 1 + 2ν g0) gives 2√3/π, which is used here.
double low_density_contact_slope();
/// g0 ≈ 1 + ν (8/3 − 2√3/π) (§9, corrected coefficient).
double low_density_contact_value(double nu);

/// The contact value from the collision rate of hard disks (Enskog, physics.md §13): a disk
/// meets 2 n σ g0 (π T_t/m)^½ others per unit time, σ = 2a, so collisions (each counted once)
/// per disk and time are N_c/(N t) = n σ g0 (π T_t/m)^½. Soft overlaps and contacts of more
/// than two disks break it in dense flows: check it at low ν first.
double enskog_contact_value(double collisions_per_disk_and_time, double number_density, double T_t,
                            double m = 1.0, double a = 1.0);

}  // namespace spinshear::analysis
