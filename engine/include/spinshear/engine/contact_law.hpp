#pragma once
// The contact law of physics.md §2 and §12 as an evaluator, in the manner of HOOMD-blue's pair
// evaluators and LAMMPS's granular sub-models: a normal law and a tangential law, each in its
// own header (engine/laws/), each with a parameter struct built from the scene, its declared
// parameters, static capability flags that tell the force loop what to compute, the size of
// its per-contact history, its potential energy and its share of the dissipation books.
// A law that is off is an empty type: the loop never reads velocities or spins for it.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "spinshear/engine/parameter_spec.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine {

inline constexpr double kContactDistance = 2.0 * kRadius;
/// The seed's pair m* = m / (2 (1 + 1/K)): tangential effective mass (physics.md §2).
inline constexpr double kTangentialMass = kMass / (2.0 * (1.0 + 1.0 / kInertiaFactor));

/// Parameters several laws share, declared once.
namespace law_parameters {
inline constexpr ParameterSpec restitution{
    "restitution",
    "",
    1.0,
    Bound{0.0, true},
    Bound{1.0, false},
    "normal restitution coefficient e of the normal law's dashpot (1: none)"};
inline constexpr ParameterSpec mu{
    "mu", "", 0.3, Bound{0.0, false}, std::nullopt, "friction coefficient μ"};
}  // namespace law_parameters

/// What the loop knows of a touching pair: unit normal k (i to j), overlap l and, when a law
/// needs them, the normal and tangential slip ξ_n, ξ_t at the half-step velocities.
struct ContactGeometry {
  double kx, ky, overlap;
  double xi_n = 0.0, xi_t = 0.0;
};

/// The two disks of a pair as a law sees them (physics.md §12): radii, their sum (the contact
/// distance), the effective mass m_ij = m_i m_j / (m_i + m_j) and radius R_ij = r_i r_j /
/// (r_i + r_j). For the seed's equal disks all of them are compile-time constants.
struct SeedPair {
  static constexpr bool sized = false;
  static constexpr double radius_i = kRadius, radius_j = kRadius;
  static constexpr double contact = kContactDistance;
  static constexpr double mass = 0.5 * kMass;
  static constexpr double radius = 0.5 * kRadius;
};
struct SizedPair {
  static constexpr bool sized = true;
  double radius_i, radius_j, contact, mass, radius;
  static SizedPair of(double ri, double rj) {
    const double mi = disk_mass(ri), mj = disk_mass(rj);
    return {ri, rj, ri + rj, mi * mj / (mi + mj), ri * rj / (ri + rj)};
  }
};

/// A normal law's force along k on j: the whole force and the dashpot's part of it.
struct NormalForce {
  double total = 0.0;
  double damping = 0.0;
};

/// The force of a touching pair: on j, (force_x, force_y); on i the opposite; the contact
/// torques −r_i f on i and −r_j f on j (friction only).
struct ContactForce {
  double normal = 0.0;    ///< normal force magnitude along k
  double damping = 0.0;   ///< the dashpot's part of `normal`
  double friction = 0.0;  ///< f, along t = (−k_y, k_x)
  double force_x = 0.0, force_y = 0.0;
  double torque_i = 0.0, torque_j = 0.0;
  double spring_energy = 0.0;         ///< ½ κ_t s² after this evaluation (spring law)
  double spring_energy_change = 0.0;  ///< its change since the last evaluation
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
  /// Doubles of per-contact memory (LAMMPS's size_history): the tangential spring's.
  static constexpr std::size_t history_size = Tangential::history_size;
  static constexpr bool dissipative = friction || Normal::dissipative;

  /// The force of one touching pair. `history` points at the pair's memory when the law has
  /// one; `Update` false evaluates it without changing it (the setup evaluation of a start).
  template <bool Update, class Pair>
  static ContactForce evaluate(const Params& p, const ContactGeometry& c, const Pair& pair,
                               double* history) {
    ContactForce out;
    const NormalForce n = Normal::force(p.normal, c, pair);
    out.normal = n.total;
    out.damping = n.damping;
    out.force_x = out.normal * c.kx;
    out.force_y = out.normal * c.ky;
    if constexpr (friction) {
      const double load = Normal::friction_load(out.normal);
      if constexpr (history_size > 0)
        out.friction = Tangential::template force<Update>(
            p.tangential, load, c, Normal::stiffness_scale(p.normal, c, pair), history,
            out.spring_energy, out.spring_energy_change);
      else
        out.friction = Tangential::force(p.tangential, load, c, pair);
      const double tx = -c.ky, ty = c.kx;
      out.force_x += out.friction * tx;
      out.force_y += out.friction * ty;
      out.torque_i = -pair.radius_i * out.friction;
      out.torque_j = -pair.radius_j * out.friction;
    }
    return out;
  }

  /// The elastic energy of a touching pair: the normal spring's and, with a spring law, the
  /// tangential spring's (physics.md §12).
  template <class Pair>
  static double potential(const Params& p, const ContactForce& f, double overlap,
                          const Pair& pair) {
    return Normal::potential(p.normal, overlap, pair) + f.spring_energy;
  }
};

}  // namespace spinshear::engine
