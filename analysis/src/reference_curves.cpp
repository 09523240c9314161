#include "spinshear/analysis/reference_curves.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace spinshear::analysis {

namespace {

void validate(const WaltonBraunModel& m) {
  if (!(m.friction_coefficient >= 0.0) || !std::isfinite(m.friction_coefficient)) {
    throw std::invalid_argument("Walton-Braun: friction coefficient mu must be >= 0");
  }
  if (!(m.restitution >= 0.0 && m.restitution <= 1.0)) {
    throw std::invalid_argument("Walton-Braun: restitution e must be in [0, 1]");
  }
  if (!(m.sticking_roughness >= -1.0 && m.sticking_roughness <= 1.0)) {
    throw std::invalid_argument("Walton-Braun: sticking roughness beta0 must be in [-1, 1]");
  }
  if (!(m.K > 0.0) || !std::isfinite(m.K))
    throw std::invalid_argument("Walton-Braun: K must be > 0");
}

void validate_impact_angle(double impact_angle, const char* where) {
  if (!(impact_angle >= 0.0 && impact_angle <= 0.5 * std::numbers::pi)) {
    throw std::invalid_argument(std::string(where) + ": impact angle must be in [0, pi/2], got " +
                                std::to_string(impact_angle));
  }
}

void validate_spin_ratio(double spin_ratio) {
  if (!(std::abs(spin_ratio) < 1.0)) {
    throw std::invalid_argument(
        "spin model: |spin ratio| = |2 a w / c| must be < 1 (the map from contact to "
        "impact angle is then one-to-one), got " +
        std::to_string(spin_ratio));
  }
}

// (1 + 1/K) μ (1 + e): the sliding slope of Walton's model.
double sliding_slope(const WaltonBraunModel& m) {
  return (1.0 + 1.0 / m.K) * m.friction_coefficient * (1.0 + m.restitution);
}

}  // namespace

// §8: −1 + s cot ϑ0 = β0 with s = (1 + 1/K) μ (1 + e) ⇒ ϑ0 = atan(s / (1 + β0)).
double walton_braun_sticking_angle(const WaltonBraunModel& model) {
  validate(model);
  return std::atan2(sliding_slope(model), 1.0 + model.sticking_roughness);
}

// §8: β(ϑ) = −1 + (1 + 1/K) μ (1 + e) cot ϑ for ϑ ≥ ϑ0, β0 below.
double walton_braun_roughness(double impact_angle, const WaltonBraunModel& model) {
  validate_impact_angle(impact_angle, "walton_braun_roughness");
  const double sticking_angle = walton_braun_sticking_angle(model);
  if (impact_angle < sticking_angle) return model.sticking_roughness;
  const double slope = sliding_slope(model);
  if (slope == 0.0) return -1.0;  // frictionless: every collision keeps ξ_t, β = −1 (also at ϑ = 0)
  // cot ϑ = cos ϑ / sin ϑ stays exact at ϑ = π/2 (where tan overflows).
  return -1.0 + slope * std::cos(impact_angle) / std::sin(impact_angle);
}

// §8: random collisions without spin, P(ϑ) = cos ϑ.
double impact_angle_density_without_spin(double impact_angle) {
  validate_impact_angle(impact_angle, "impact_angle_density_without_spin");
  return std::cos(impact_angle);
}

// §8: inverse of tan ϑ = tan Θ − ς sec Θ on Θ ∈ (−π/2, π/2). With u = tan ϑ, t = tan Θ:
// (t − u)² = ς² (1 + t²) ⇒ (1 − ς²) t² − 2 u t + u² − ς² = 0 ⇒
// t = [u ± |ς| √(u² + 1 − ς²)] / (1 − ς²); the root with sign(t − u) = sign(ς) (because
// t − u = ς sec Θ and sec Θ > 0) is t = [u + ς √(u² + 1 − ς²)] / (1 − ς²).
double spin_model_tan_contact_angle(double signed_impact_angle, double spin_ratio) {
  validate_spin_ratio(spin_ratio);
  if (!(std::abs(signed_impact_angle) <= 0.5 * std::numbers::pi)) {
    throw std::invalid_argument("spin model: signed impact angle must be in [-pi/2, pi/2]");
  }
  const double u = std::tan(signed_impact_angle);
  const double s = spin_ratio;
  return (u + s * std::sqrt(u * u + 1.0 - s * s)) / (1.0 - s * s);
}

// Derivation of the density (§8 model, corrected result).
// Model: b = 2a sin Θ uniform in [−2a, 2a] ⇒ sin Θ uniform in [−1, 1] ⇒ Θ has density
// p(Θ) = cos Θ / 2 on (−π/2, π/2). The signed impact angle ϑ follows from
// tan ϑ = (sin Θ − ς) / cos Θ, with d tan ϑ / dΘ = (1 − ς sin Θ) / cos²Θ > 0 for |ς| < 1
// (one-to-one onto (−π/2, π/2)). So dϑ/dΘ = cos²ϑ (1 − ς sin Θ) / cos²Θ and
//   P̃(ϑ) = p(Θ) |dΘ/dϑ| = cos³Θ / [2 cos²ϑ (1 − ς sin Θ)].
// With t = tan Θ, cos Θ = (1 + t²)^(−½) and 1 − ς sin Θ = (√(1 + t²) − ς t)/√(1 + t²), i.e.
//   P̃(ϑ) = 1 / [2 (1 + t²)(√(1 + t²) − ς t) cos²ϑ].
// §8 prints cos ϑ in place of cos²ϑ; that version is not normalised (π/4 at ς = 0).
double spin_model_signed_impact_angle_density(double signed_impact_angle, double spin_ratio) {
  const double t = spin_model_tan_contact_angle(signed_impact_angle, spin_ratio);  // validates
  const double one_plus_t2 = 1.0 + t * t;
  const double tan_angle = std::tan(signed_impact_angle);
  const double inverse_cos2_angle = 1.0 + tan_angle * tan_angle;  // 1 / cos²ϑ
  const double value =
      inverse_cos2_angle / (2.0 * one_plus_t2 * (std::sqrt(one_plus_t2) - spin_ratio * t));
  // At |ϑ| = π/2 the density tends to 0; guard the 0·∞ of the floating-point tan there.
  return std::isfinite(value) ? value : 0.0;
}

// §8: P(ϑ) = P̃(ϑ) + P̃(−ϑ) on [0, π/2].
double spin_model_impact_angle_density(double impact_angle, double spin_ratio) {
  validate_impact_angle(impact_angle, "spin_model_impact_angle_density");
  return spin_model_signed_impact_angle_density(impact_angle, spin_ratio) +
         spin_model_signed_impact_angle_density(-impact_angle, spin_ratio);
}

}  // namespace spinshear::analysis
