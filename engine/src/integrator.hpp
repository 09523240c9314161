#pragma once
// Velocity Verlet of physics.md §5 over particle ranges, specialised at compile time on the
// effects: contact torques only with friction, the body torque only when τ̃ ≠ 0, the affine
// drift and the Lees–Edwards re-entry only under shear, each disk's own mass and inertia only
// for disks of several sizes. It computes with the particles, the box and the neighbour
// list's displacement books only.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "size_policy.hpp"
#include "spinshear/engine/box.hpp"
#include "spinshear/engine/contact_sums.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/particles.hpp"
#include "vector_targets.hpp"

namespace spinshear::engine::integrator {

/// What the drift leaves for the step: the running max of |P_i|², and whether a disk left
/// [0, L)² or is not finite (then the re-entry pass runs).
struct DriftResult {
  double max_sq;
  bool outside;
};

/// First half kick and drift (§5), fused with the peculiar displacement bookkeeping of the
/// neighbour list and the test for disks outside the box, over particles [begin, end).
template <bool Spins, class Torque, class Boundary, class Sizes>
[[gnu::always_inline]] inline DriftResult kick_drift_body(
    Particles& particles, PeculiarDisplacements& books, const LeesEdwardsBox& box, double tau,
    const sizes::View& sizes, std::size_t begin, std::size_t end, double max_sq) {
  const double dt = box.dt(), half_dt = 0.5 * dt;
  const double length = box.length(), half_length = 0.5 * length;
  const double gamma_dot = box.gamma_dot();
  double* __restrict x = particles.x.data();
  double* __restrict y = particles.y.data();
  double* __restrict vx = particles.vx.data();
  double* __restrict vy = particles.vy.data();
  double* __restrict omega = particles.omega.data();
  const double* __restrict fx = particles.fx.data();
  const double* __restrict fy = particles.fy.data();
  const double* __restrict torque = particles.torque.data();
  double* __restrict px = books.x.data();
  double* __restrict py = books.y.data();
  [[maybe_unused]] const double* __restrict kick_linear = sizes.kick_linear;
  [[maybe_unused]] const double* __restrict kick_angular = sizes.kick_angular;
  int outside = 0;
  // One branch-free loop that the compiler vectorises.
#pragma omp simd reduction(max : max_sq) reduction(| : outside)
  for (std::size_t i = begin; i < end; ++i) {
    if constexpr (Sizes::sized) {
      vx[i] += fx[i] * kick_linear[i];
      vy[i] += fy[i] * kick_linear[i];
      if constexpr (Spins) omega[i] += torque[i] * kick_angular[i];
    } else {
      vx[i] += fx[i] * (half_dt / kMass);
      vy[i] += fy[i] * (half_dt / kMass);
      if constexpr (Spins) omega[i] += torque[i] * (half_dt / kInertia);
    }
    if constexpr (Torque::active) omega[i] -= tau * half_dt;  // body torque −I τ̃ ẑ (§4)
    if constexpr (Boundary::sheared)
      px[i] += (vx[i] - gamma_dot * (y[i] - half_length)) * dt;
    else
      px[i] += vx[i] * dt;
    py[i] += vy[i] * dt;
    x[i] += vx[i] * dt;
    y[i] += vy[i] * dt;
    const double p_sq = px[i] * px[i] + py[i] * py[i];
    max_sq = p_sq > max_sq ? p_sq : max_sq;
    // Written so that NaN counts as outside.
    outside |= !((x[i] >= 0.0) & (x[i] < length) & (y[i] >= 0.0) & (y[i] < length));
  }
  return {max_sq, outside != 0};
}

/// Stops the run: a position (or the velocity that moved it) is not finite.
[[noreturn]] void throw_non_finite(std::uint64_t step, double dt);

/// The rare re-entries through the boundaries (§3), in a pass whose branches are almost never
/// taken: through y = L, y − L, x − Δ, c_x − γ̇L; through y = 0 the reverse. `next_offset` is
/// Δ at `step`, the step the drift arrives at. A disk with y in (−ulp(L)/2, 0) would round to
/// y + L = L, i.e. onto the bottom edge again: it stays there, at y = 0, without the shift.
/// A non-finite coordinate fails every test below: the return is false and the caller stops
/// the run at this step (`throw_non_finite`; no exception leaves a threaded region).
template <class Boundary>
[[nodiscard]] bool reenter(Particles& particles, const LeesEdwardsBox& box, double next_offset,
                           std::size_t begin, std::size_t end) {
  const double length = box.length();
  const double image_velocity = box.image_velocity();
  double* __restrict x = particles.x.data();
  double* __restrict y = particles.y.data();
  double* __restrict vx = particles.vx.data();
  bool finite = true;
  for (std::size_t i = begin; i < end; ++i) {
    if (!(y[i] >= 0.0 && y[i] < length)) [[unlikely]] {
      if (!std::isfinite(y[i])) {
        finite = false;
        continue;
      }
      if (y[i] >= length) {
        y[i] = box.wrap(y[i]);
        if constexpr (Boundary::sheared) {
          x[i] -= next_offset;
          vx[i] -= image_velocity;
        }
      } else if (y[i] + length >= length) {
        y[i] = 0.0;  // −ulp(L)/2 < y < 0: still at the bottom edge
      } else {
        y[i] = box.wrap(y[i]);
        if constexpr (Boundary::sheared) {
          x[i] += next_offset;
          vx[i] += image_velocity;
        }
      }
    }
    if (!(x[i] >= 0.0 && x[i] < length)) [[unlikely]] {
      if (!std::isfinite(x[i])) {
        finite = false;
        continue;
      }
      x[i] = box.wrap(x[i]);
    }
  }
  return finite;
}

/// Second half kick (§5) over particles [begin, end).
template <bool Spins, class Torque, class Sizes>
[[gnu::always_inline]] inline void kick_body(Particles& particles, double half_dt, double tau,
                                             const sizes::View& sizes, std::size_t begin,
                                             std::size_t end) {
  double* __restrict vx = particles.vx.data();
  double* __restrict vy = particles.vy.data();
  double* __restrict omega = particles.omega.data();
  const double* __restrict fx = particles.fx.data();
  const double* __restrict fy = particles.fy.data();
  const double* __restrict torque = particles.torque.data();
  [[maybe_unused]] const double* __restrict kick_linear = sizes.kick_linear;
  [[maybe_unused]] const double* __restrict kick_angular = sizes.kick_angular;
#pragma omp simd
  for (std::size_t i = begin; i < end; ++i) {
    if constexpr (Sizes::sized) {
      vx[i] += fx[i] * kick_linear[i];
      vy[i] += fy[i] * kick_linear[i];
      if constexpr (Spins) omega[i] += torque[i] * kick_angular[i];
    } else {
      vx[i] += fx[i] * (half_dt / kMass);
      vy[i] += fy[i] * (half_dt / kMass);
      if constexpr (Spins) omega[i] += torque[i] * (half_dt / kInertia);
    }
    if constexpr (Torque::active) omega[i] -= tau * half_dt;
  }
}

// The particle loops on each vector path (docs/engine.md, vector paths): the same body
// compiled for x86-64-v2, AVX2 and AVX-512. The engine is built with -ffp-contract=off, so no
// path fuses a multiply and an add: every path rounds every operation as the baseline does,
// and the results are the same bit for bit.
#define SPINSHEAR_PARTICLE_LOOPS(suffix, target)                                                 \
  template <bool Spins, class Torque, class Boundary, class Sizes>                               \
  target DriftResult kick_drift_##suffix(                                                        \
      Particles& particles, PeculiarDisplacements& books, const LeesEdwardsBox& box, double tau, \
      const sizes::View& sizes, std::size_t begin, std::size_t end, double max_sq) {             \
    return kick_drift_body<Spins, Torque, Boundary, Sizes>(particles, books, box, tau, sizes,    \
                                                           begin, end, max_sq);                  \
  }                                                                                              \
  template <bool Spins, class Torque, class Sizes>                                               \
  target void kick_##suffix(Particles& particles, double half_dt, double tau,                    \
                            const sizes::View& sizes, std::size_t begin, std::size_t end) {      \
    kick_body<Spins, Torque, Sizes>(particles, half_dt, tau, sizes, begin, end);                 \
  }
SPINSHEAR_FOR_EACH_VECTOR_PATH(SPINSHEAR_PARTICLE_LOOPS)
#undef SPINSHEAR_PARTICLE_LOOPS

template <bool Spins, class Torque, class Boundary, class Sizes>
DriftResult kick_drift(VectorPath path, Particles& particles, PeculiarDisplacements& books,
                       const LeesEdwardsBox& box, double tau, const sizes::View& sizes,
                       std::size_t begin, std::size_t end, double max_sq) {
#if defined(__x86_64__)
  if (path == VectorPath::avx512)
    return kick_drift_avx512<Spins, Torque, Boundary, Sizes>(particles, books, box, tau, sizes,
                                                             begin, end, max_sq);
  if (path == VectorPath::avx2)
    return kick_drift_avx2<Spins, Torque, Boundary, Sizes>(particles, books, box, tau, sizes, begin,
                                                           end, max_sq);
#endif
  (void)path;
  return kick_drift_baseline<Spins, Torque, Boundary, Sizes>(particles, books, box, tau, sizes,
                                                             begin, end, max_sq);
}

template <bool Spins, class Torque, class Sizes>
void kick(VectorPath path, Particles& particles, double half_dt, double tau,
          const sizes::View& sizes, std::size_t begin, std::size_t end) {
#if defined(__x86_64__)
  if (path == VectorPath::avx512)
    return kick_avx512<Spins, Torque, Sizes>(particles, half_dt, tau, sizes, begin, end);
  if (path == VectorPath::avx2)
    return kick_avx2<Spins, Torque, Sizes>(particles, half_dt, tau, sizes, begin, end);
#endif
  (void)path;
  kick_baseline<Spins, Torque, Sizes>(particles, half_dt, tau, sizes, begin, end);
}

}  // namespace spinshear::engine::integrator
