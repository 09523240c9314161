#pragma once
// Hertz's normal law in the form LAMMPS's `hertz` gives disks (physics.md §12):
// F_n = k_n a l with the contact radius a = √(R_ij l), so F_n = k_n √R_ij l^{3/2}, and the
// viscoelastic dashpot of Tsuji et al. (1992), F_d = α √(m_ij k_n a) ξ_n, whose restitution
// e does not depend on the impact speed. α is chosen so that a head-on collision has exactly
// the scene's e (hertz_damping_coefficient); LAMMPS's `damping tsuji` takes the same α from
// a polynomial fit instead (docs/engine.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "spinshear/engine/contact_law.hpp"

namespace spinshear::engine {

/// α of Tsuji's dashpot whose head-on collision has restitution e: the root of
/// e(α) = e, where e(α) is the rebound speed of x'' = −x^{3/2} − α x^{1/4} x', x(0) = 0,
/// x'(0) = 1 (the pair's equation in units of its own overlap and time scales, in which
/// masses, radii, k_n and the impact speed drop out). 0 for e = 1.
double hertz_damping_coefficient(double restitution);
/// e(α) of that collision, integrated by RK4 (the map above, for tests and the docs).
double hertz_restitution(double alpha);

struct HertzNormal {
  static constexpr std::string_view name = "hertz";
  static constexpr std::array<const ParameterSpec*, 1> parameters = {&law_parameters::restitution};
  struct Params {
    double stiffness = kStiffness;  ///< k_n
    double alpha = 0.0;             ///< Tsuji's damping coefficient
  };
  static Params params(const Scene& s) {
    return {kStiffness, hertz_damping_coefficient(s.restitution)};
  }
  static constexpr bool needs_velocity = true;
  static constexpr bool dissipative = true;
  template <class Pair>
  static double contact_radius(const ContactGeometry& c, const Pair& pair) {
    return std::sqrt(c.overlap * pair.radius);
  }
  template <class Pair>
  static NormalForce force(const Params& p, const ContactGeometry& c, const Pair& pair) {
    const double stiffness = p.stiffness * contact_radius(c, pair);  // k_n a
    const double damping = p.alpha * std::sqrt(pair.mass * stiffness) * c.xi_n;
    return {stiffness * c.overlap + damping, damping};
  }
  static double friction_load(double normal_force) { return std::max(normal_force, 0.0); }
  /// A tangential spring stiffens with the contact as the normal one does: κ_t ∝ a, as in
  /// LAMMPS's gran/hertz/history.
  template <class Pair>
  static double stiffness_scale(const Params&, const ContactGeometry& c, const Pair& pair) {
    return contact_radius(c, pair);
  }
  /// (2/5) k_n √R l^{5/2}.
  template <class Pair>
  static double potential(const Params& p, double overlap, const Pair& pair) {
    return 0.4 * p.stiffness * std::sqrt(overlap * pair.radius) * overlap * overlap;
  }
};

}  // namespace spinshear::engine
