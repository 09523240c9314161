#pragma once
// The Cundall–Strack tangential spring with static friction (physics.md §12), step for step
// as LAMMPS's gran/hooke/history computes it with γ_t = 0: the shear displacement s grows by
// ξ_t t Δt, is projected into the current tangent plane (its part along k removed), gives the
// force κ_t s on j (−κ_t s on i), and where κ_t |s| > μ F_n both are scaled down to the
// Coulomb limit. Its memory per contact: s (two components) and the spring's energy
// ½ κ_t s² at the last evaluation, for the energy books. The history is zero when a contact
// begins and is zeroed when it ends (engine/contact_history.hpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "spinshear/engine/contact_law.hpp"

namespace spinshear::engine {

namespace law_parameters {
inline constexpr ParameterSpec tangential_stiffness{
    "tangential_stiffness",
    "",
    2.0 / 7.0,
    Bound{0.0, true},
    Bound{1.0, false},
    "κ_t/κ_n of the tangential spring (tangential = spring; 2/7 by default)"};
}  // namespace law_parameters

struct SpringFriction {
  static constexpr std::string_view name = "spring";
  static constexpr std::array<const ParameterSpec*, 2> parameters = {
      &law_parameters::mu, &law_parameters::tangential_stiffness};
  struct Params {
    double mu = 0.0;
    double stiffness = 0.0;  ///< κ_t = (κ_t/κ_n) κ_n, times the normal law's stiffness scale
    double dt = 0.0;
  };
  static Params params(const Scene& s, double dt) {
    return {s.mu, s.tangential_stiffness * kStiffness, dt};
  }
  static constexpr bool active = true;
  /// s_x, s_y, and ½ κ_t s² after the last evaluation.
  static constexpr std::size_t history_size = 3;
  enum : std::size_t { kShearX = 0, kShearY = 1, kEnergy = 2 };
  /// The memory that changes sign when the pair's two disks swap roles (LAMMPS negates the
  /// shear of the partner's copy likewise): s is the slip of the first disk on the second.
  static constexpr unsigned kOddUnderSwap = (1u << kShearX) | (1u << kShearY);

  /// f along t; `history` the pair's memory, advanced when `Update`; `energy` the spring's
  /// energy after this evaluation and `energy_change` its change since the last one.
  template <bool Update>
  static double force(const Params& p, double normal_force, const ContactGeometry& c,
                      double stiffness_scale, double* history, double& energy,
                      double& energy_change) {
    const double tx = -c.ky, ty = c.kx;
    double sx = history[kShearX], sy = history[kShearY];
    if constexpr (Update) {
      sx += c.xi_t * tx * p.dt;
      sy += c.xi_t * ty * p.dt;
      const double along_k = sx * c.kx + sy * c.ky;
      sx -= along_k * c.kx;
      sy -= along_k * c.ky;
    }
    const double stiffness = p.stiffness * stiffness_scale;
    double f = stiffness * (sx * tx + sy * ty);
    const double magnitude = stiffness * std::sqrt(sx * sx + sy * sy);
    const double limit = p.mu * normal_force;
    if (magnitude > limit) {  // sliding: the spring is stretched no further than μ F_n / κ_t
      const double scale = limit / magnitude;
      sx *= scale;
      sy *= scale;
      f *= scale;
    }
    energy = 0.5 * stiffness * (sx * sx + sy * sy);
    energy_change = 0.0;
    if constexpr (Update) {
      energy_change = energy - history[kEnergy];
      history[kShearX] = sx;
      history[kShearY] = sy;
      history[kEnergy] = energy;
    }
    return f;
  }
};

}  // namespace spinshear::engine
