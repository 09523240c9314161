#pragma once
// The pair loop: the contact law over the Verlet list, each pair once (Newton's third law),
// with observers that see every touching pair. Observers are types too: none (plain step),
// measuring (contact stress and dissipation, physics.md §6), tracking (collisions, §7).
// It computes with the particles, the box, the pair list, the sizes and the contact memory
// only; the Simulation that drives it is a layer above.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "size_policy.hpp"
#include "spinshear/engine/box.hpp"
#include "spinshear/engine/collision_tracker.hpp"
#include "spinshear/engine/contact_law.hpp"
#include "spinshear/engine/contact_sums.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/particles.hpp"
#include "vector_targets.hpp"

namespace spinshear::engine::forces {

/// The power f ξ_t(n+1) and F_d ξ_n(n+1) of one contact's dissipative forces at the velocities
/// after the step's last kick (physics.md §6). Velocity Verlet applies the force F(n+1),
/// evaluated from v(n+½), in two half kicks: v(n+½) → v(n+1) and v(n+1) → v(n+3/2). In a kick
/// the work of a force is its impulse times the mean of the slip before and after, and both
/// kicks change the slip by the same amount, so the work over the two is exactly F Δt times
/// the slip at v(n+1). One formula for the engine's D, D_n and each collision's own books.
template <bool Friction, bool Damping, class Sizes>
inline void contact_power(const DissipatingContact& c, const Particles& p, const sizes::View& v,
                          double& friction, double& normal) {
  const double dvx = p.vx[c.j] - p.vx[c.i] + c.image_dvx, dvy = p.vy[c.j] - p.vy[c.i];
  if constexpr (Friction) {
    double spin;
    if constexpr (Sizes::sized)
      spin = v.radius[c.i] * p.omega[c.i] + v.radius[c.j] * p.omega[c.j];
    else
      spin = kRadius * (p.omega[c.i] + p.omega[c.j]);
    friction = c.friction * ((dvx * c.ky - dvy * c.kx) + spin);
  }
  if constexpr (Damping) normal = c.damping * -(dvx * c.kx + dvy * c.ky);
}

/// D = Σ f ξ_t(n+1), D_n = Σ F_d ξ_n(n+1) over the contacts kept by a measuring step. Call
/// with the velocities v(n+1), after the step's last kick. Adds to friction_work_sum and
/// normal_work_sum.
template <bool Friction, bool Damping, class Sizes>
void add_work(const std::vector<DissipatingContact>& contacts, const Particles& p,
              const sizes::View& v, ContactSums& sums) {
  double friction_work = 0.0, normal_work = 0.0;
  for (const DissipatingContact& c : contacts) {
    double friction = 0.0, normal = 0.0;
    contact_power<Friction, Damping, Sizes>(c, p, v, friction, normal);
    if constexpr (Friction) friction_work += friction;
    if constexpr (Damping) normal_work += normal;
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

/// Collision tracking: notes the touching pairs and, when the collisions keep energy books
/// (`Books`: the law does work and the sink wants them), their dissipative forces for them, and
/// raises the deepest overlap of the pair's collision in place (collision_tracker.hpp): a few
/// stores, in ascending pair order, for about one pair in a hundred at ν = 0.7.
template <bool Books>
struct TrackingObserver {
  std::uint32_t* __restrict pairs;
  PairBooks* __restrict books;
  DissipatingContact* __restrict contacts;
  std::size_t count = 0;
  void on_contact(const PairContact& c) {
    pairs[count] = c.pair;
    double& deepest = books[c.pair].max_overlap;
    deepest = std::max(deepest, c.geometry.overlap);
    if constexpr (Books)
      contacts[count] = {
          c.i, c.j, c.geometry.kx, c.geometry.ky, c.image_dvx, c.force.friction, c.force.damping};
    ++count;
  }
};

/// Sums of a measuring step (physics.md §6), from the very forces the integrator applies.
template <class Law, class Sizes>
struct MeasuringObserver {
  typename Law::Params params;
  sizes::View sizes;
  ContactSums sums;
  std::vector<DissipatingContact>* dissipating;  ///< for add_work after the last kick
  void on_contact(const PairContact& c) {
    const ContactForce& f = c.force;
    // σ^(c)_ji A = Σ F_i^{i→j} (x^i − x^j)_j with x^i − x^j = −d (§6; for any sizes, §12)
    sums.stress_sum[0][0] -= f.force_x * c.dx;
    sums.stress_sum[0][1] -= f.force_y * c.dx;
    sums.stress_sum[1][0] -= f.force_x * c.dy;
    sums.stress_sum[1][1] -= f.force_y * c.dy;
    sums.potential_energy +=
        Law::potential(params, f, c.geometry.overlap, Sizes::pair(sizes, c.i, c.j));
    sums.max_overlap = std::max(sums.max_overlap, c.geometry.overlap);
    ++sums.contacts;
    if constexpr (Law::history_size > 0) sums.spring_energy_change += f.spring_energy_change;
    if constexpr (Law::friction)
      sums.friction_power_sum += std::abs(f.friction) * std::abs(c.geometry.xi_t);
    if constexpr (Law::dissipative)
      dissipating->push_back(
          {c.i, c.j, c.geometry.kx, c.geometry.ky, c.image_dvx, f.friction, f.damping});
  }
};

/// What the pair loop computes with, besides the law's parameters.
struct PairArrays {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict vx;
  const double* __restrict vy;
  const double* __restrict omega;
  sizes::View sizes;
  /// The contact memory, Law::history_size doubles per listed pair (contact_history.hpp).
  double* __restrict history;
};

inline PairArrays pair_arrays(const Particles& p, const sizes::View& sizes, double* history) {
  return {p.x.data(), p.y.data(), p.vx.data(), p.vy.data(), p.omega.data(), sizes, history};
}

/// Whether pair (i, j) touches, and then its image separation and contact geometry with the
/// slip velocities its law needs (physics.md §2, §3, §12): one code for the serial and the
/// threaded pair loop.
template <class Law, class Boundary, class Sizes>
inline bool touching_contact(const LeesEdwardsBox& box, const PairArrays& a,
                             const typename Sizes::Pair& pair, std::uint32_t i, std::uint32_t j,
                             double delta, Separation& s, ContactGeometry& g) {
  s = box.image<Boundary::sheared>(a.x[j] - a.x[i], a.y[j] - a.y[i], delta);
  const double distance_sq = s.dx * s.dx + s.dy * s.dy;
  if (distance_sq >= pair.contact * pair.contact) return false;
  const double distance = std::sqrt(distance_sq);
  const double inverse_distance = 1.0 / distance;
  g = ContactGeometry{s.dx * inverse_distance, s.dy * inverse_distance, pair.contact - distance};
  if constexpr (Law::needs_velocity) {
    const double dvx = a.vx[j] - a.vx[i] + s.dvx, dvy = a.vy[j] - a.vy[i];
    // ξ = (c_i − c_j) + (r_i ω_i + r_j ω_j) t, t = (−k_y, k_x) (§2, §12)
    if constexpr (Law::needs_xi_n) g.xi_n = -(dvx * g.kx + dvy * g.ky);
    if constexpr (Law::needs_xi_t) {
      double spin;
      if constexpr (Sizes::sized)
        spin = pair.radius_i * a.omega[i] + pair.radius_j * a.omega[j];
      else
        spin = kRadius * (a.omega[i] + a.omega[j]);
      g.xi_t = (dvx * g.ky - dvy * g.kx) + spin;
    }
  }
  return true;
}

/// The force of listed pair p = (i, j) if it touches, its memory advanced when `Update`.
template <class Law, class Boundary, class Sizes, bool Update>
[[gnu::always_inline]] inline bool pair_force(const LeesEdwardsBox& box,
                                              const typename Law::Params& params,
                                              const PairArrays& a, std::uint32_t p, std::uint32_t i,
                                              std::uint32_t j, double delta, Separation& s,
                                              ContactGeometry& g, ContactForce& f) {
  const typename Sizes::Pair pair = Sizes::pair(a.sizes, i, j);
  if (!touching_contact<Law, Boundary, Sizes>(box, a, pair, i, j, delta, s, g)) return false;
  double* memory = nullptr;
  if constexpr (Law::history_size > 0)
    memory = a.history + static_cast<std::size_t>(p) * Law::history_size;
  f = Law::template evaluate<Update>(params, g, pair, memory);
  return true;
}

/// One listed pair of the loop: if it touches, its force by the law, added to both ends
/// (Newton's third law: −F on i, +F on j, the torques −r_i f and −r_j f, physics.md §2). One
/// code for the serial and the threaded pair loop, so that both add in the same way.
template <class Law, class Boundary, class Sizes, bool Update>
[[gnu::always_inline]] inline bool add_pair_force(const LeesEdwardsBox& box,
                                                  const typename Law::Params& params,
                                                  const PairArrays& a, double* __restrict fx,
                                                  double* __restrict fy, double* __restrict torque,
                                                  std::uint32_t p, std::uint32_t i, std::uint32_t j,
                                                  double delta, Separation& s, ContactGeometry& g,
                                                  ContactForce& f) {
  if (!pair_force<Law, Boundary, Sizes, Update>(box, params, a, p, i, j, delta, s, g, f))
    return false;
  if constexpr (Law::friction) {
    torque[i] += f.torque_i;
    torque[j] += f.torque_j;
  }
  fx[j] += f.force_x;
  fy[j] += f.force_y;
  fx[i] -= f.force_x;
  fy[i] -= f.force_y;
  return true;
}

// The pair filter: which listed pairs touch. Most listed pairs do not (at ν = 0.7 about one
// in a hundred touches), so the loop first computes every pair's image separation and d² in a
// branch-free pass that the compiler vectorises (with gathers on the wide paths), and then
// takes the touching pairs in list order. The separation is the one of LeesEdwardsBox::image,
// operation for operation (the selects only pick the branch), so the test d² < (r_i + r_j)²
// decides exactly as the scalar loop's, and the forces, their order and their sums are
// unchanged.
template <bool Sheared, bool Sized>
[[gnu::always_inline]] inline void touch_flags_body(
    const LeesEdwardsBox& box, const double* __restrict x, const double* __restrict y,
    const double* __restrict radius, const std::uint32_t* __restrict first,
    const std::uint32_t* __restrict second, double delta, std::size_t begin, std::size_t end,
    std::uint8_t* __restrict flags) {
  const double length = box.length(), half = 0.5 * length;
  const double inverse_length = 1.0 / length;
  constexpr double seed_contact_sq = kContactDistance * kContactDistance;
#pragma omp simd
  for (std::size_t p = begin; p < end; ++p) {
    const std::uint32_t i = first[p], j = second[p];
    double dx = x[j] - x[i], dy = y[j] - y[i];
    // a − (−b) = a + b and a − 0 = a exactly: the shifts are image's additions.
    const double sign =
        static_cast<double>(static_cast<int>(dy > half) - static_cast<int>(dy < -half));
    dy -= sign * length;
    if constexpr (Sheared) dx -= sign * delta;
    dx -= length * std::rint(dx * inverse_length);
    if constexpr (Sized) {
      const double contact = radius[i] + radius[j];
      flags[p] = static_cast<std::uint8_t>((dx * dx + dy * dy) < contact * contact);
    } else {
      flags[p] = static_cast<std::uint8_t>((dx * dx + dy * dy) < seed_contact_sq);
    }
  }
}

#define SPINSHEAR_TOUCH_FLAGS(suffix, target)                                                     \
  template <bool Sheared, bool Sized>                                                             \
  target void touch_flags_##suffix(const LeesEdwardsBox& box, const double* x, const double* y,   \
                                   const double* radius, const std::uint32_t* first,              \
                                   const std::uint32_t* second, double delta, std::size_t begin,  \
                                   std::size_t end, std::uint8_t* flags) {                        \
    touch_flags_body<Sheared, Sized>(box, x, y, radius, first, second, delta, begin, end, flags); \
  }
SPINSHEAR_FOR_EACH_VECTOR_PATH(SPINSHEAR_TOUCH_FLAGS)
#undef SPINSHEAR_TOUCH_FLAGS

/// Scratch of the pair filter: a flag per listed pair and the touching pairs in list order.
struct PairScratch {
  VectorPath path = VectorPath::baseline;
  std::vector<std::uint8_t> flags;
  std::vector<std::uint32_t> touching;
  void reserve(std::size_t pairs) {
    if (flags.size() < pairs) flags.resize(pairs);
    if (touching.size() < pairs) touching.resize(pairs);
  }
};

/// The touching pairs of [begin, end) in list order into `out`; returns their count.
template <class Boundary, class Sizes>
std::size_t touching_pairs(VectorPath path, const LeesEdwardsBox& box, const PairArrays& a,
                           const NeighbourList& list, double delta, std::size_t begin,
                           std::size_t end, std::uint8_t* flags, std::uint32_t* out) {
  const double* x = a.x;
  const double* y = a.y;
  const double* radius = a.sizes.radius;
  const std::uint32_t* first = list.first().data();
  const std::uint32_t* second = list.second().data();
  constexpr bool sheared = Boundary::sheared, sized = Sizes::sized;
#if defined(__x86_64__)
  if (path == VectorPath::avx512)
    touch_flags_avx512<sheared, sized>(box, x, y, radius, first, second, delta, begin, end, flags);
  else if (path == VectorPath::avx2)
    touch_flags_avx2<sheared, sized>(box, x, y, radius, first, second, delta, begin, end, flags);
  else
#endif
    touch_flags_baseline<sheared, sized>(box, x, y, radius, first, second, delta, begin, end,
                                         flags);
  // Eight flags (0 or 1) at a time: most words are zero.
  std::size_t count = 0, p = begin;
  for (; p + 8 <= end; p += 8) {
    std::uint64_t word;
    std::memcpy(&word, flags + p, sizeof word);
    while (word != 0) {
      out[count++] =
          static_cast<std::uint32_t>(p + static_cast<std::size_t>(__builtin_ctzll(word)) / 8);
      word &= word - 1;
    }
  }
  for (; p < end; ++p)
    if (flags[p]) out[count++] = static_cast<std::uint32_t>(p);
  return count;
}

/// The serial pair loop; returns the number of touching pairs (in scratch.touching).
template <class Law, class Boundary, class Sizes, bool Update, class... Observers>
std::size_t accumulate(const typename Law::Params& law_params, Particles& particles,
                       const PairArrays& arrays, const NeighbourList& list,
                       const LeesEdwardsBox& the_box, double delta, PairScratch& scratch,
                       Observers&... observers) {
  // Local copies: the stores into the force arrays cannot alias them, so the loop keeps the
  // box and the law's parameters in registers.
  const LeesEdwardsBox box = the_box;
  const typename Law::Params params = law_params;
  const PairArrays a = arrays;
  const std::size_t n = particles.size();
  double* __restrict fx = particles.fx.data();
  double* __restrict fy = particles.fy.data();
  double* __restrict torque = particles.torque.data();
  std::fill(fx, fx + n, 0.0);
  std::fill(fy, fy + n, 0.0);
  if constexpr (Law::friction) std::fill(torque, torque + n, 0.0);

  const std::uint32_t* __restrict first = list.first().data();
  const std::uint32_t* __restrict second = list.second().data();
  const std::size_t pairs = list.pair_count();
  scratch.reserve(pairs);
  const std::size_t touching = touching_pairs<Boundary, Sizes>(
      scratch.path, box, a, list, delta, 0, pairs, scratch.flags.data(), scratch.touching.data());
  for (std::size_t k = 0; k < touching; ++k) {
    const std::uint32_t p = scratch.touching[k];
    const std::uint32_t i = first[p], j = second[p];
    Separation s{};
    ContactGeometry g{};
    ContactForce f{};
    if (!add_pair_force<Law, Boundary, Sizes, Update>(box, params, a, fx, fy, torque, p, i, j,
                                                      delta, s, g, f))
      continue;
    if constexpr (sizeof...(Observers) > 0) {
      const PairContact contact{static_cast<std::uint32_t>(p), i, j, s.dvx, s.dx, s.dy, g, f};
      (observers.on_contact(contact), ...);
    }
  }
  return touching;
}

// The threaded pair loop (docs/engine.md, threads). The particles, in cell order, are cut
// into one contiguous range per thread, and the pair list (sorted by first particle) with
// them. A pair whose second particle lies in a later range crosses: it is evaluated on its
// own into a slot; the range of its second particle adds the slot before its own pairs (all
// crossing pairs into a particle come before its range's pairs in the list), and its first
// particle's range subtracts it at the pair's own place. Every particle's force thus takes
// the serial loop's additions in the serial loop's order: bitwise the serial result, with no
// atomics and no per-pair stores but for the few crossing pairs.
struct PairPartition {
  std::vector<std::size_t> particle_begin, pair_begin;  ///< per range, and the end
  std::vector<std::size_t> crossing_begin;              ///< each range's crossing slots
  std::vector<std::size_t> incoming_begin;              ///< each range's incoming entries
  std::vector<std::uint32_t> crossing_pair;             ///< ascending
  /// Per crossing slot: the force and the geometry the tracker and the books need.
  struct Slot {
    ContactForce force;
    double kx, ky, image_dvx, overlap;
  };
  std::vector<Slot> slots;
  std::vector<std::uint8_t> touching;
  /// (second particle, slot) of every crossing pair, sorted by particle, then slot.
  std::vector<std::uint32_t> incoming_particle, incoming_slot;

  std::size_t ranges() const { return particle_begin.size() - 1; }

  /// Cuts `n` particles into `parts` ranges of about equal work. A particle costs about what
  /// a listed pair costs (the kicks and the drift against the pair filter: 20 and 17
  /// instructions, callgrind), so a range ends where particles plus pairs before it reach its
  /// share: cut by pairs alone, a dilute box gave one thread most of the particles.
  void build(const NeighbourList& list, std::size_t n, std::size_t parts) {
    const std::size_t pairs = list.pair_count();
    const std::uint32_t* first = list.first().data();
    const std::uint32_t* second = list.second().data();
    auto pairs_before = [&](std::size_t particle) {
      return static_cast<std::size_t>(std::lower_bound(first, first + pairs, particle) - first);
    };
    particle_begin.assign(parts + 1, n);
    pair_begin.assign(parts + 1, pairs);
    particle_begin[0] = 0;
    pair_begin[0] = 0;
    for (std::size_t t = 1; t < parts; ++t) {
      const std::size_t share = (n + pairs) * t / parts;
      std::size_t low = particle_begin[t - 1], high = n;  // the first particle whose cost ≥ share
      while (low < high) {
        const std::size_t mid = low + (high - low) / 2;
        if (mid + pairs_before(mid) < share)
          low = mid + 1;
        else
          high = mid;
      }
      particle_begin[t] = low;
      pair_begin[t] = pairs_before(low);
    }
    crossing_pair.clear();
    crossing_begin.assign(parts + 1, 0);
    std::vector<std::uint64_t> incoming;
    for (std::size_t t = 0; t < parts; ++t) {
      crossing_begin[t] = crossing_pair.size();
      for (std::size_t p = pair_begin[t]; p < pair_begin[t + 1]; ++p)
        if (second[p] >= particle_begin[t + 1]) {
          incoming.push_back((static_cast<std::uint64_t>(second[p]) << 32) | crossing_pair.size());
          crossing_pair.push_back(static_cast<std::uint32_t>(p));
        }
    }
    crossing_begin[parts] = crossing_pair.size();
    std::sort(incoming.begin(), incoming.end());
    incoming_particle.resize(incoming.size());
    incoming_slot.resize(incoming.size());
    incoming_begin.assign(parts + 1, incoming.size());
    std::size_t range = 0;
    for (std::size_t e = 0; e < incoming.size(); ++e) {
      incoming_particle[e] = static_cast<std::uint32_t>(incoming[e] >> 32);
      incoming_slot[e] = static_cast<std::uint32_t>(incoming[e]);
      while (range < parts && incoming_particle[e] >= particle_begin[range])
        incoming_begin[range++] = e;
    }
    slots.resize(crossing_pair.size());
    touching.resize(crossing_pair.size());
  }
  std::size_t memory_bytes() const {
    return crossing_pair.capacity() * sizeof(std::uint32_t) + slots.capacity() * sizeof(Slot) +
           touching.capacity() +
           (incoming_particle.capacity() + incoming_slot.capacity()) * sizeof(std::uint32_t);
  }
};

/// Pass 1: the crossing pairs of one range into their slots.
template <class Law, class Boundary, class Sizes>
void evaluate_crossing(const typename Law::Params& law_params, const PairArrays& arrays,
                       const NeighbourList& list, const LeesEdwardsBox& the_box, double delta,
                       PairPartition& part, std::size_t range) {
  const LeesEdwardsBox box = the_box;
  const typename Law::Params params = law_params;
  const PairArrays a = arrays;
  const std::uint32_t* first = list.first().data();
  const std::uint32_t* second = list.second().data();
  for (std::size_t c = part.crossing_begin[range]; c < part.crossing_begin[range + 1]; ++c) {
    const std::uint32_t p = part.crossing_pair[c], i = first[p], j = second[p];
    Separation s{};
    ContactGeometry g{};
    ContactForce f{};
    part.touching[c] =
        pair_force<Law, Boundary, Sizes, true>(box, params, a, p, i, j, delta, s, g, f);
    if (!part.touching[c]) continue;
    part.slots[c] = {f, g.kx, g.ky, s.dvx, g.overlap};
  }
}

/// Pass 2: the forces of one range's particles, from the incoming crossing slots and then the
/// range's own pairs in list order. Notes touching pairs for tracking in ascending order;
/// returns the range's count of touching pairs (its stretch of scratch.touching, which starts
/// at the range's first pair) and sets `tracked` to the count noted for tracking.
template <class Law, class Boundary, class Sizes, bool Track, bool Books>
std::size_t accumulate_range(const typename Law::Params& law_params, Particles& particles,
                             const PairArrays& arrays, const NeighbourList& list,
                             const LeesEdwardsBox& the_box, double delta, const PairPartition& part,
                             std::size_t range, PairScratch& scratch,
                             [[maybe_unused]] TrackingObserver<Books>& tracking) {
  const LeesEdwardsBox box = the_box;
  const typename Law::Params params = law_params;
  const PairArrays a = arrays;
  double* __restrict fx = particles.fx.data();
  double* __restrict fy = particles.fy.data();
  double* __restrict torque = particles.torque.data();
  const std::size_t begin = part.particle_begin[range], end = part.particle_begin[range + 1];
  std::fill(fx + begin, fx + end, 0.0);
  std::fill(fy + begin, fy + end, 0.0);
  if constexpr (Law::friction) std::fill(torque + begin, torque + end, 0.0);
  for (std::size_t e = part.incoming_begin[range]; e < part.incoming_begin[range + 1]; ++e) {
    const std::uint32_t c = part.incoming_slot[e], j = part.incoming_particle[e];
    if (!part.touching[c]) continue;
    const ContactForce& f = part.slots[c].force;
    if constexpr (Law::friction) torque[j] += f.torque_j;
    fx[j] += f.force_x;
    fy[j] += f.force_y;
  }
  const std::uint32_t* __restrict first = list.first().data();
  const std::uint32_t* __restrict second = list.second().data();
  // The range's touching pairs (its stretch of the shared scratch); a crossing pair's slot is
  // the first crossing pair at or after it.
  const std::size_t pair_begin = part.pair_begin[range];
  std::uint32_t* const touching = scratch.touching.data() + pair_begin;
  const std::size_t touching_count =
      touching_pairs<Boundary, Sizes>(scratch.path, box, a, list, delta, pair_begin,
                                      part.pair_begin[range + 1], scratch.flags.data(), touching);
  std::size_t crossing = part.crossing_begin[range];
  for (std::size_t k = 0; k < touching_count; ++k) {
    const std::uint32_t p = touching[k];
    const std::uint32_t i = first[p], j = second[p];
    if (j >= end) [[unlikely]] {
      while (part.crossing_pair[crossing] < p) ++crossing;
      const std::size_t c = crossing;
      if (!part.touching[c]) continue;
      const PairPartition::Slot& slot = part.slots[c];
      if constexpr (Law::friction) torque[i] += slot.force.torque_i;
      fx[i] -= slot.force.force_x;
      fy[i] -= slot.force.force_y;
      if constexpr (Track) {
        ContactGeometry g{slot.kx, slot.ky, slot.overlap};
        tracking.on_contact({p, i, j, slot.image_dvx, 0.0, 0.0, g, slot.force});
      }
      continue;
    }
    Separation s{};
    ContactGeometry g{};
    ContactForce f{};
    if (!add_pair_force<Law, Boundary, Sizes, true>(box, params, a, fx, fy, torque, p, i, j, delta,
                                                    s, g, f))
      continue;
    if constexpr (Track) tracking.on_contact({p, i, j, s.dvx, s.dx, s.dy, g, f});
  }
  return touching_count;
}

}  // namespace spinshear::engine::forces
