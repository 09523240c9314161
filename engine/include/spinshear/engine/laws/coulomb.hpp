#pragma once
// Kinetic Coulomb friction without memory (physics.md §2, the seed): the capped rule (the
// default) and the raw sign law, and the empty law of μ = 0.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "spinshear/engine/contact_law.hpp"

namespace spinshear::engine {

/// No tangential force: μ = 0. Empty, so it costs nothing.
struct NoFriction {
  static constexpr std::string_view name = "none";
  struct Params {};
  static Params params(const Scene&, double) { return {}; }
  static constexpr bool active = false;
  static constexpr std::size_t history_size = 0;
  template <class Pair>
  static double force(const Params&, double, const ContactGeometry&, const Pair&) {
    return 0.0;
  }
};

/// Kinetic Coulomb friction f = sign(ξ_t) μ F_n, capped so that one step's impulse cannot
/// reverse ξ_t: |f| ≤ m* |ξ_t| / Δt with the pair's tangential effective mass
/// m* = m_ij / (1 + 1/K) (physics.md §2; m/(2(1 + 1/K)) for equal disks).
struct CappedCoulomb {
  static constexpr std::string_view name = "coulomb";
  static constexpr std::array<const ParameterSpec*, 1> parameters = {&law_parameters::mu};
  struct Params {
    double mu = 0.0;
    double cap_rate = 0.0;           ///< m* / Δt of the seed's pair
    double cap_rate_per_mass = 0.0;  ///< 1 / ((1 + 1/K) Δt): m* / Δt = m_ij × this
  };
  static Params params(const Scene& s, double dt) {
    return {s.mu, kTangentialMass / dt, 1.0 / ((1.0 + 1.0 / kInertiaFactor) * dt)};
  }
  static constexpr bool active = true;
  static constexpr std::size_t history_size = 0;
  template <class Pair>
  static double force(const Params& p, double normal_force, const ContactGeometry& c,
                      const Pair& pair) {
    const double limit = p.mu * normal_force;
    double cap_rate;
    if constexpr (Pair::sized)
      cap_rate = p.cap_rate_per_mass * pair.mass;
    else
      cap_rate = p.cap_rate;
    return std::copysign(std::min(limit, cap_rate * std::abs(c.xi_t)), c.xi_t);
  }
};

/// The raw sign law f = sign(ξ_t) μ F_n, selectable to show its cost and error.
struct SignCoulomb {
  static constexpr std::string_view name = "coulomb";
  static constexpr std::array<const ParameterSpec*, 1> parameters = {&law_parameters::mu};
  struct Params {
    double mu = 0.0;
  };
  static Params params(const Scene& s, double) { return {s.mu}; }
  static constexpr bool active = true;
  static constexpr std::size_t history_size = 0;
  template <class Pair>
  static double force(const Params& p, double normal_force, const ContactGeometry& c, const Pair&) {
    const double limit = p.mu * normal_force;
    return c.xi_t > 0.0 ? limit : (c.xi_t < 0.0 ? -limit : 0.0);
  }
};

}  // namespace spinshear::engine
