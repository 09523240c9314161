#pragma once
// The contact law of physics.md §2 as an evaluator, in the manner of HOOMD-blue's pair
// evaluators: a normal law and a tangential law, each with a parameter struct built from the
// scene, static capability flags that tell the force loop what to compute, and one evaluate.
// A law that is off is an empty type: the loop never reads velocities or spins for it.
#include <algorithm>
#include <cmath>

#include "spinshear/engine/scene.hpp"

namespace spinshear::engine {

inline constexpr double kContactDistance = 2.0 * kRadius;
/// m* = m / (2 (1 + 1/K)): tangential effective mass of a pair (physics.md §2).
inline constexpr double kTangentialMass = kMass / (2.0 * (1.0 + 1.0 / kInertiaFactor));

/// What the loop knows of a touching pair: unit normal k (i to j), overlap l and, when a law
/// needs them, the normal and tangential slip ξ_n, ξ_t at the half-step velocities.
struct ContactGeometry {
  double kx, ky, overlap;
  double xi_n = 0.0, xi_t = 0.0;
};

/// Hooke's normal spring κ l without damping (e = 1).
struct HookeNormal {
  struct Params {
    double stiffness = kStiffness;
  };
  static Params params(const Scene&) { return {}; }
  static constexpr bool needs_velocity = false;
  static constexpr bool dissipative = false;
  static double force(const Params& p, const ContactGeometry& c) { return p.stiffness * c.overlap; }
  /// The normal load that bounds the friction force: the whole normal force.
  static double friction_load(double normal_force) { return normal_force; }
  static double damping_force(const Params&, const ContactGeometry&) { return 0.0; }
  static double potential(const Params& p, double overlap) {
    return 0.5 * p.stiffness * overlap * overlap;
  }
};

/// Damping γ_n of a linear dashpot that gives the Hooke spring of a pair of reduced mass
/// m/2 the restitution e: ζ = −ln e / √(π² + ln² e), γ_n = 2 ζ √(κ m/2) (docs/engine.md).
inline double normal_damping(double restitution) {
  const double log_e = std::log(restitution);
  const double zeta = -log_e / std::sqrt(M_PI * M_PI + log_e * log_e);
  return 2.0 * zeta * std::sqrt(kStiffness * 0.5 * kMass);
}

/// Hooke spring and linear viscous dashpot, F_n = κ l + γ_n ξ_n (ξ_n > 0 approaching). The
/// force is not clipped at zero: the analytic e holds for the full linear law until l = 0, and
/// near the end of a contact it pulls slightly. Friction is bounded by max(F_n, 0).
struct DampedHookeNormal {
  struct Params {
    double stiffness = kStiffness;
    double damping = 0.0;  ///< γ_n
  };
  static Params params(const Scene& s) { return {kStiffness, normal_damping(s.restitution)}; }
  static constexpr bool needs_velocity = true;
  static constexpr bool dissipative = true;
  static double force(const Params& p, const ContactGeometry& c) {
    return p.stiffness * c.overlap + p.damping * c.xi_n;
  }
  static double friction_load(double normal_force) { return std::max(normal_force, 0.0); }
  /// The dashpot's part of the normal force, along k on j.
  static double damping_force(const Params& p, const ContactGeometry& c) {
    return p.damping * c.xi_n;
  }
  static double potential(const Params& p, double overlap) {
    return 0.5 * p.stiffness * overlap * overlap;
  }
};

/// No tangential force: μ = 0. Empty, so it costs nothing.
struct NoFriction {
  struct Params {};
  static Params params(const Scene&, double) { return {}; }
  static constexpr bool active = false;
  static double force(const Params&, double, double) { return 0.0; }
};

/// Kinetic Coulomb friction f = sign(ξ_t) μ κ l, capped so that one step's impulse cannot
/// reverse ξ_t: |f| ≤ m* |ξ_t| / Δt (physics.md §2, the default).
struct CappedCoulomb {
  struct Params {
    double mu = 0.0;
    double cap_rate = 0.0;  ///< m* / Δt
  };
  static Params params(const Scene& s, double dt) { return {s.mu, kTangentialMass / dt}; }
  static constexpr bool active = true;
  static double force(const Params& p, double normal_force, double xi_t) {
    const double limit = p.mu * normal_force;
    return std::copysign(std::min(limit, p.cap_rate * std::abs(xi_t)), xi_t);
  }
};

/// The raw sign law f = sign(ξ_t) μ κ l, selectable to show its cost and error.
struct SignCoulomb {
  struct Params {
    double mu = 0.0;
  };
  static Params params(const Scene& s, double) { return {s.mu}; }
  static constexpr bool active = true;
  static double force(const Params& p, double normal_force, double xi_t) {
    const double limit = p.mu * normal_force;
    return xi_t > 0.0 ? limit : (xi_t < 0.0 ? -limit : 0.0);
  }
};

/// The force of a touching pair: on j, (force_x, force_y); on i the opposite; the contact
/// torque −a f on both (friction only).
struct ContactForce {
  double normal = 0.0;    ///< normal force magnitude along k
  double friction = 0.0;  ///< f, along t = (−k_y, k_x)
  double force_x = 0.0, force_y = 0.0;
  double torque = 0.0;
};

template <class Normal, class Tangential>
struct ContactLaw {
  using NormalLaw = Normal;
  using TangentialLaw = Tangential;
  struct Params {
    typename Normal::Params normal;
    [[no_unique_address]] typename Tangential::Params tangential;
  };
  static Params params(const Scene& s, double dt) {
    return {Normal::params(s), Tangential::params(s, dt)};
  }

  static constexpr bool friction = Tangential::active;
  static constexpr bool needs_xi_t = friction;
  static constexpr bool needs_xi_n = Normal::needs_velocity;
  static constexpr bool needs_velocity = needs_xi_t || needs_xi_n;

  static ContactForce evaluate(const Params& p, const ContactGeometry& c) {
    ContactForce out;
    out.normal = Normal::force(p.normal, c);
    out.force_x = out.normal * c.kx;
    out.force_y = out.normal * c.ky;
    if constexpr (friction) {
      out.friction = Tangential::force(p.tangential, Normal::friction_load(out.normal), c.xi_t);
      const double tx = -c.ky, ty = c.kx;
      out.force_x += out.friction * tx;
      out.force_y += out.friction * ty;
      out.torque = -kRadius * out.friction;
    }
    return out;
  }
};

}  // namespace spinshear::engine
