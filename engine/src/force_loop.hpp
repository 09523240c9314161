#pragma once
// The pair loop: the contact law over the Verlet list, each pair once (Newton's third law),
// with observers that see every touching pair. Observers are types too: none (plain step),
// measuring (contact stress and dissipation, physics.md §6), tracking (collisions, §7).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/contact_law.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine::forces {

/// The energy the dissipative forces of one evaluation remove (physics.md §6). Velocity Verlet
/// applies the force F(n+1), evaluated from v(n+½), in two half kicks: v(n+½) → v(n+1) and
/// v(n+1) → v(n+3/2). In a kick the work of a force is its impulse times the mean of the slip
/// before and after, and both kicks change the slip by the same amount, so the work over the
/// two is exactly F Δt times the slip at v(n+1): D = Σ f ξ_t(n+1), D_n = Σ γ_n ξ_n(n+½) ξ_n(n+1).
/// Call with the velocities v(n+1), after the step's last kick. Adds to friction_work_sum and
/// normal_work_sum.
template <bool Friction, bool Damping>
void add_work(const std::vector<DissipatingContact>& contacts, const Particles& p,
              ContactSums& sums) {
  double friction_work = 0.0, normal_work = 0.0;
  for (const DissipatingContact& c : contacts) {
    const double dvx = p.vx[c.j] - p.vx[c.i] + c.image_dvx, dvy = p.vy[c.j] - p.vy[c.i];
    if constexpr (Friction)
      friction_work +=
          c.friction * ((dvx * c.ky - dvy * c.kx) + kRadius * (p.omega[c.i] + p.omega[c.j]));
    if constexpr (Damping) normal_work += c.damping * -(dvx * c.kx + dvy * c.ky);
  }
  sums.friction_work_sum += friction_work;
  sums.normal_work_sum += normal_work;
}

/// A touching pair as the loop saw it.
struct PairContact {
  std::uint32_t pair, i, j;
  double image_dvx;  ///< velocity of j's image relative to j, along x
  double dx, dy;     ///< d = r_j − r_i under the minimum image
  ContactGeometry geometry;
  ContactForce force;
};

/// Collision tracking: notes the touching pairs and their overlaps, two sequential stores
/// for about one pair in a hundred at ν = 0.7.
struct TrackingObserver {
  std::uint32_t* __restrict pairs;
  double* __restrict overlaps;
  std::size_t count = 0;
  void on_contact(const PairContact& c) {
    pairs[count] = c.pair;
    overlaps[count++] = c.geometry.overlap;
  }
};

/// Sums of a measuring step (physics.md §6), from the very forces the integrator applies.
template <class Law>
struct MeasuringObserver {
  typename Law::Params params;
  ContactSums sums;
  std::vector<DissipatingContact>* dissipating;  ///< for add_work after the last kick
  void on_contact(const PairContact& c) {
    const ContactForce& f = c.force;
    // σ^(c)_ji A = Σ F_i^{i→j} (x^i − x^j)_j with x^i − x^j = −d (§6)
    sums.stress_sum[0][0] -= f.force_x * c.dx;
    sums.stress_sum[0][1] -= f.force_y * c.dx;
    sums.stress_sum[1][0] -= f.force_x * c.dy;
    sums.stress_sum[1][1] -= f.force_y * c.dy;
    sums.potential_energy += Law::NormalLaw::potential(params.normal, c.geometry.overlap);
    sums.max_overlap = std::max(sums.max_overlap, c.geometry.overlap);
    ++sums.contacts;
    if constexpr (Law::friction)
      sums.friction_power_sum += std::abs(f.friction) * std::abs(c.geometry.xi_t);
    if constexpr (Law::friction || Law::NormalLaw::dissipative) {
      const double damping = Law::NormalLaw::damping_force(params.normal, c.geometry);
      dissipating->push_back(
          {c.i, c.j, c.geometry.kx, c.geometry.ky, c.image_dvx, f.friction, damping});
    }
  }
};

/// Whether pair (i, j) touches, and then its image separation and contact geometry with the
/// slip velocities its law needs (physics.md §2, §3): one code for the serial and the threaded
/// pair loop.
template <class Law, class Boundary>
inline bool touching_contact(const LeesEdwardsBox& box, const double* __restrict x,
                             const double* __restrict y, const double* __restrict vx,
                             const double* __restrict vy, const double* __restrict omega,
                             std::uint32_t i, std::uint32_t j, double delta, Separation& s,
                             ContactGeometry& g) {
  s = box.image<Boundary::sheared>(x[j] - x[i], y[j] - y[i], delta);
  const double distance_sq = s.dx * s.dx + s.dy * s.dy;
  if (distance_sq >= kContactDistance * kContactDistance) return false;
  const double distance = std::sqrt(distance_sq);
  const double inverse_distance = 1.0 / distance;
  g = ContactGeometry{s.dx * inverse_distance, s.dy * inverse_distance,
                      kContactDistance - distance};
  if constexpr (Law::needs_velocity) {
    const double dvx = vx[j] - vx[i] + s.dvx, dvy = vy[j] - vy[i];
    // ξ = (c_i − c_j) + a (ω_i + ω_j) t, t = (−k_y, k_x) (§2)
    if constexpr (Law::needs_xi_n) g.xi_n = -(dvx * g.kx + dvy * g.ky);
    if constexpr (Law::needs_xi_t)
      g.xi_t = (dvx * g.ky - dvy * g.kx) + kRadius * (omega[i] + omega[j]);
  }
  return true;
}

template <class Law, class Boundary, class... Observers>
void accumulate(const typename Law::Params& law_params, Particles& particles,
                const NeighbourList& list, const LeesEdwardsBox& the_box, double delta,
                Observers&... observers) {
  // Local copies: the stores into the force arrays cannot alias them, so the loop keeps the
  // box and the law's parameters in registers.
  const LeesEdwardsBox box = the_box;
  const typename Law::Params params = law_params;
  const std::size_t n = particles.size();
  const double* __restrict x = particles.x.data();
  const double* __restrict y = particles.y.data();
  const double* __restrict vx = particles.vx.data();
  const double* __restrict vy = particles.vy.data();
  const double* __restrict omega = particles.omega.data();
  double* __restrict fx = particles.fx.data();
  double* __restrict fy = particles.fy.data();
  double* __restrict torque = particles.torque.data();
  std::fill(fx, fx + n, 0.0);
  std::fill(fy, fy + n, 0.0);
  if constexpr (Law::friction) std::fill(torque, torque + n, 0.0);

  const std::uint32_t* __restrict first = list.first.data();
  const std::uint32_t* __restrict second = list.second.data();
  const std::size_t pairs = list.pair_count();
  for (std::size_t p = 0; p < pairs; ++p) {
    const std::uint32_t i = first[p], j = second[p];
    Separation s{};
    ContactGeometry g{};
    if (!touching_contact<Law, Boundary>(box, x, y, vx, vy, omega, i, j, delta, s, g)) continue;
    const ContactForce f = Law::evaluate(params, g);
    if constexpr (Law::friction) {
      torque[i] += f.torque;
      torque[j] += f.torque;
    }
    fx[j] += f.force_x;
    fy[j] += f.force_y;
    fx[i] -= f.force_x;
    fy[i] -= f.force_y;
    if constexpr (sizeof...(Observers) > 0) {
      const PairContact contact{static_cast<std::uint32_t>(p), i, j, s.dvx, s.dx, s.dy, g, f};
      (observers.on_contact(contact), ...);
    }
  }
}

// The threaded pair loop (docs/engine.md, threads). Pass 1 evaluates every listed pair on its
// own (a pure function of the pair) into per-pair slots; pass 2 gathers each particle's forces
// from its pairs in ascending pair order, with + where it is second and − where it is first:
// the very sequence of additions the serial loop makes, so the result is bitwise that of the
// serial loop for every thread count. Non-touching pairs are skipped, as there.
struct PairForces {
  std::vector<double> fx, fy, torque;
  std::vector<std::uint8_t> touching;
};

/// Pass 1 over pairs [begin, end); notes touching pairs for tracking in ascending order.
template <class Law, class Boundary, bool Track>
std::size_t evaluate_pairs(const typename Law::Params& law_params, const Particles& particles,
                           const NeighbourList& list, const LeesEdwardsBox& the_box, double delta,
                           PairForces& out, std::size_t begin, std::size_t end,
                           std::uint32_t* __restrict touching_pairs,
                           double* __restrict touching_overlaps) {
  const LeesEdwardsBox box = the_box;
  const typename Law::Params params = law_params;
  const double* __restrict x = particles.x.data();
  const double* __restrict y = particles.y.data();
  const double* __restrict vx = particles.vx.data();
  const double* __restrict vy = particles.vy.data();
  const double* __restrict omega = particles.omega.data();
  double* __restrict pfx = out.fx.data();
  double* __restrict pfy = out.fy.data();
  double* __restrict ptorque = out.torque.data();
  std::uint8_t* __restrict touching = out.touching.data();
  const std::uint32_t* __restrict first = list.first.data();
  const std::uint32_t* __restrict second = list.second.data();
  std::size_t count = 0;
  for (std::size_t p = begin; p < end; ++p) {
    const std::uint32_t i = first[p], j = second[p];
    Separation s{};
    ContactGeometry g{};
    touching[p] = touching_contact<Law, Boundary>(box, x, y, vx, vy, omega, i, j, delta, s, g);
    if (!touching[p]) continue;
    const ContactForce f = Law::evaluate(params, g);
    pfx[p] = f.force_x;
    pfy[p] = f.force_y;
    if constexpr (Law::friction) ptorque[p] = f.torque;
    if constexpr (Track) {
      touching_pairs[count] = static_cast<std::uint32_t>(p);
      touching_overlaps[count++] = g.overlap;
    }
  }
  return count;
}

/// Pass 2 over particles [begin, end): `incidence` lists each particle's pairs in ascending
/// order, each as 2 p + 1 where the particle is the pair's second and 2 p where it is first.
template <class Law>
void gather(const PairForces& in, const std::vector<std::uint32_t>& start,
            const std::vector<std::uint64_t>& incidence, Particles& particles, std::size_t begin,
            std::size_t end) {
  double* __restrict fx = particles.fx.data();
  double* __restrict fy = particles.fy.data();
  double* __restrict torque = particles.torque.data();
  for (std::size_t i = begin; i < end; ++i) {
    double sx = 0.0, sy = 0.0, st = 0.0;
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::uint64_t code = incidence[k];
      const std::uint64_t p = code >> 1;
      if (!in.touching[p]) continue;
      if (code & 1) {
        sx += in.fx[p];
        sy += in.fy[p];
      } else {
        sx -= in.fx[p];
        sy -= in.fy[p];
      }
      if constexpr (Law::friction) st += in.torque[p];
    }
    fx[i] = sx;
    fy[i] = sy;
    if constexpr (Law::friction) torque[i] = st;
  }
}

}  // namespace spinshear::engine::forces
