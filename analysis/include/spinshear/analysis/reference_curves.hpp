#pragma once
// Reference curves of the collision statistics (physics.md §8, figure 4): Walton–Braun
// roughness β(ϑ), the impact-angle density of random collisions without spin, and the
// spin model's impact-angle density. ϑ = atan(|ξ_t| / ξ_n) ∈ [0, π/2] is the impact angle.
//
// Correction to §8 (derived in reference_curves.cpp, checked in
// tests/analysis/reference_curves_test.cpp): the spin model's density of the signed angle is
//   P̃(ϑ) = 1 / [2 (1 + tan²Θ)(√(1 + tan²Θ) − ς tan Θ) cos²ϑ]
// with cos²ϑ, not cos ϑ as §8 prints it (with cos ϑ, ς = 0 gives P = cos²ϑ, whose integral
// over [0, π/2] is π/4, not 1, and which is not the "P(ϑ) = cos ϑ" of random collisions).
// Also, b = 2a sin Θ must be uniform in [−2a, 2a] (every impact parameter that makes two
// disks of radius a touch), not in [−a, a] as §8 prints it; only then does Θ cover
// (−π/2, π/2) and ς = 0 reduce to P(ϑ) = cos ϑ.

namespace spinshear::analysis {

/// Parameters of Walton's sliding/sticking roughness model (§8).
struct WaltonBraunModel {
  double friction_coefficient = 0.0;  ///< μ ≥ 0
  double restitution = 1.0;           ///< e ∈ [0, 1]
  double sticking_roughness = 0.0;    ///< β0 ∈ [−1, 1], the roughness of sticking collisions
  double K = 0.5;                     ///< I = K m a²
};

/// ϑ0 where −1 + (1 + 1/K) μ (1 + e) cot ϑ0 = β0, i.e. tan ϑ0 = (1 + 1/K) μ (1 + e) / (1 + β0).
double walton_braun_sticking_angle(const WaltonBraunModel& model);
/// β(ϑ) = −1 + (1 + 1/K) μ (1 + e) cot ϑ for ϑ ≥ ϑ0, β0 for ϑ < ϑ0 (§8).
double walton_braun_roughness(double impact_angle, const WaltonBraunModel& model);

/// P(ϑ) = cos ϑ on [0, π/2]: random collisions without spin (§8).
double impact_angle_density_without_spin(double impact_angle);

/// Spin model (§8), ς = 2 a w / c ∈ (−1, 1): tan Θ of the contact angle that gives the signed
/// impact angle ϑ ∈ (−π/2, π/2) through tan ϑ = tan Θ − ς / cos Θ:
/// tan Θ = [tan ϑ + ς √(tan²ϑ + 1 − ς²)] / (1 − ς²).
double spin_model_tan_contact_angle(double signed_impact_angle, double spin_ratio);
/// Density P̃ of the signed impact angle ϑ ∈ (−π/2, π/2) in the spin model (corrected, see above):
/// P̃(ϑ) = 1 / [2 (1 + tan²Θ)(√(1 + tan²Θ) − ς tan Θ) cos²ϑ].
double spin_model_signed_impact_angle_density(double signed_impact_angle, double spin_ratio);
/// Symmetrised density of the impact angle ϑ = |signed ϑ| ∈ [0, π/2]: P(ϑ) = P̃(ϑ) + P̃(−ϑ) (§8).
double spin_model_impact_angle_density(double impact_angle, double spin_ratio);

}  // namespace spinshear::analysis
