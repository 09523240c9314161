#pragma once
// Hooke's normal law (physics.md §2, the seed): a linear spring κ l and, for a restitution
// e < 1, a linear viscous dashpot γ_n ξ_n beside it (docs/engine.md, normal damping).
#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "spinshear/engine/contact_law.hpp"

namespace spinshear::engine {

/// ζ = −ln e / √(π² + ln² e): the damping ratio of a linear oscillator with restitution e.
inline double damping_ratio(double restitution) {
  const double log_e = std::log(restitution);
  return -log_e / std::sqrt(M_PI * M_PI + log_e * log_e);
}

/// Damping γ_n of a linear dashpot that gives the Hooke spring of a pair of reduced mass
/// m/2 the restitution e: γ_n = 2 ζ √(κ m/2) (docs/engine.md).
inline double normal_damping(double restitution) {
  return 2.0 * damping_ratio(restitution) * std::sqrt(kStiffness * 0.5 * kMass);
}

/// Hooke's spring κ l without damping (e = 1).
struct HookeNormal {
  static constexpr std::string_view name = "hooke";
  static constexpr std::array<const ParameterSpec*, 1> parameters = {&law_parameters::restitution};
  struct Params {
    double stiffness = kStiffness;
  };
  static Params params(const Scene&) { return {}; }
  static constexpr bool needs_velocity = false;
  static constexpr bool dissipative = false;
  template <class Pair>
  static NormalForce force(const Params& p, const ContactGeometry& c, const Pair&) {
    return {p.stiffness * c.overlap, 0.0};
  }
  /// The normal load that bounds the friction force: the whole normal force.
  static double friction_load(double normal_force) { return normal_force; }
  /// κ_n of the pair, to which a tangential spring's κ_t is proportional: constant.
  template <class Pair>
  static double stiffness_scale(const Params&, const ContactGeometry&, const Pair&) {
    return 1.0;
  }
  template <class Pair>
  static double potential(const Params& p, double overlap, const Pair&) {
    return 0.5 * p.stiffness * overlap * overlap;
  }
};

/// Hooke spring and linear viscous dashpot, F_n = κ l + γ_n ξ_n (ξ_n > 0 approaching), with
/// γ_n = 2 ζ √(κ m_ij) for the pair's effective mass, so that every pair has the restitution
/// e. The force is not clipped at zero: the analytic e holds for the full linear law until
/// l = 0, and near the end of a contact it pulls slightly. Friction is bounded by max(F_n, 0).
struct DampedHookeNormal {
  static constexpr std::string_view name = "hooke";
  static constexpr std::array<const ParameterSpec*, 1> parameters = {&law_parameters::restitution};
  struct Params {
    double stiffness = kStiffness;
    double damping = 0.0;   ///< γ_n of the seed's pair (m_ij = m/2)
    double two_zeta = 0.0;  ///< 2 ζ, for pairs of other masses
  };
  static Params params(const Scene& s) {
    return {kStiffness, normal_damping(s.restitution), 2.0 * damping_ratio(s.restitution)};
  }
  static constexpr bool needs_velocity = true;
  static constexpr bool dissipative = true;
  template <class Pair>
  static NormalForce force(const Params& p, const ContactGeometry& c, const Pair& pair) {
    double damping;
    if constexpr (Pair::sized)
      damping = p.two_zeta * std::sqrt(p.stiffness * pair.mass) * c.xi_n;
    else
      damping = p.damping * c.xi_n;
    return {p.stiffness * c.overlap + damping, damping};
  }
  static double friction_load(double normal_force) { return std::max(normal_force, 0.0); }
  template <class Pair>
  static double stiffness_scale(const Params&, const ContactGeometry&, const Pair&) {
    return 1.0;
  }
  template <class Pair>
  static double potential(const Params& p, double overlap, const Pair&) {
    return 0.5 * p.stiffness * overlap * overlap;
  }
};

}  // namespace spinshear::engine
