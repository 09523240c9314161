#include "spinshear/engine/bond_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "bond_pairs.hpp"
#include "spinshear/engine/simulation.hpp"
#include "vector_targets.hpp"

namespace spinshear::engine {

namespace {
// exp(6 i θ) of the bond (dx, dy) without trigonometry: z⁶ / |z|⁶ with z = dx + i dy, the same
// seen from either end of the bond (θ and θ + π: (−z)⁶ = z⁶); 1 for z = 0, as atan2(0, 0) = 0.
struct Bond {
  double re, im;
};
[[gnu::always_inline]] inline Bond sixfold(double dx, double dy, double r_sq) {
  const double re2 = dx * dx - dy * dy, im2 = 2.0 * dx * dy;          // z²
  const double re3 = re2 * dx - im2 * dy, im3 = re2 * dy + im2 * dx;  // z³
  const bool at_zero = r_sq == 0.0;
  const double r_sq_safe = at_zero ? 1.0 : r_sq;
  const double scale = 1.0 / (r_sq_safe * r_sq_safe * r_sq_safe);  // 1 / |z|⁶
  return {at_zero ? 1.0 : (re3 * re3 - im3 * im3) * scale, 2.0 * re3 * im3 * scale};
}

// The bond of each listed pair (bond_pairs.hpp): exp(6 i θ) and a weight of 1 within the cutoff,
// 0 beyond it. For disks of several sizes (physics.md §12) the cutoff of a pair is
// kBondCutoff (r_i + r_j) / 2a. LeesEdwardsBox::minimum_image's arithmetic, operation for
// operation, written without branches, so that the loop is vectorised (this file is compiled
// with -fno-trapping-math, which lets the compiler evaluate both sides of a choice; no result
// changes: the engine never traps on floating point).
template <bool Sized>
[[gnu::always_inline]] inline void listed_bonds_body(const Particles& p, const LeesEdwardsBox& box,
                                                     double delta, double cutoff,
                                                     const BondPairs& pairs,
                                                     double* __restrict bond_re,
                                                     double* __restrict bond_im,
                                                     double* __restrict weight) {
  const double* const __restrict x = p.x.data();
  const double* const __restrict y = p.y.data();
  const double* const __restrict radius = Sized ? p.radius.data() : nullptr;
  const std::uint32_t* const __restrict first = pairs.first().data();
  const std::uint32_t* const __restrict second = pairs.partner().data();
  const double length = box.length(), half = 0.5 * length, inverse = 1.0 / length;
  const double cutoff_sq = cutoff * cutoff;
  const std::size_t count = pairs.partner().size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    double dx = x[j] - x[i], dy = y[j] - y[i];
    const bool above = dy > half, below = dy < -half;
    dx = above ? dx - delta : (below ? dx + delta : dx);
    dy = above ? dy - length : (below ? dy + length : dy);
    dx -= length * std::rint(dx * inverse);
    const double r_sq = dx * dx + dy * dy;
    double bonded;
    if constexpr (Sized) {
      const double reach = cutoff * (radius[i] + radius[j]) / (2.0 * kRadius);
      bonded = r_sq < reach * reach ? 1.0 : 0.0;
    } else {
      bonded = r_sq < cutoff_sq ? 1.0 : 0.0;
    }
    const Bond bond = sixfold(dx, dy, r_sq);
    bond_re[k] = bonded * bond.re;
    bond_im[k] = bonded * bond.im;
    weight[k] = bonded;
  }
}

// Each disk's sums over its bonds, row by row of the list: one order whenever it was built.
void bond_sums(std::size_t n, const BondPairs& pairs, const double* bond_re, const double* bond_im,
               const double* weight, double* re, double* im, double* count) {
  const std::uint32_t* const start = pairs.start().data();
  const std::uint32_t* const partner = pairs.partner().data();
  for (std::size_t i = 0; i < n; ++i) {
    double own_re = 0, own_im = 0, own_count = 0;
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::uint32_t j = partner[k];
      own_re += bond_re[k];
      own_im += bond_im[k];
      own_count += weight[k];
      re[j] += bond_re[k];
      im[j] += bond_im[k];
      count[j] += weight[k];
    }
    re[i] += own_re;
    im[i] += own_im;
    count[i] += own_count;
  }
}

// The disks' ψ6 from their sums, in place of them: divided by at least six, so that a disk with
// one or two neighbours is not "perfectly ordered" (a disk without bonds has ψ = 0 and adds
// nothing), and |ψ6| as a square root (std::abs calls hypot) in place of the bond count. Returns
// the disks above kCrystallineOrder (an integer: any order).
[[gnu::always_inline]] inline std::size_t disk_order_body(std::size_t n, double* __restrict re,
                                                          double* __restrict im,
                                                          double* __restrict count) {
  std::size_t crystalline = 0;
#pragma omp simd reduction(+ : crystalline)
  for (std::size_t k = 0; k < n; ++k) {
    const double inverse = 1.0 / std::max(count[k], 6.0);
    const double psi_re = re[k] * inverse, psi_im = im[k] * inverse;
    const double magnitude = std::sqrt(psi_re * psi_re + psi_im * psi_im);
    re[k] = psi_re;
    im[k] = psi_im;
    count[k] = magnitude;
    crystalline += magnitude > kCrystallineOrder ? 1 : 0;
  }
  return crystalline;
}

// The sums over the disks in kLanes fixed lanes, disk k in lane k mod kLanes, added lane after
// lane at the end: one order on every vector path and for any compiler (a vector of lanes adds
// element by element).
constexpr std::size_t kLanes = 8;
using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
struct LaneSums {
  Lanes local{}, re{}, im{};
};
[[gnu::always_inline]] inline void lane_sums_body(std::size_t n, const double* re, const double* im,
                                                  const double* magnitude, LaneSums& sums) {
  Lanes local{}, total_re{}, total_im{};
  const std::size_t whole = n - n % kLanes;
  for (std::size_t round = 0; round < whole; round += kLanes) {
    Lanes m, r, i;
    std::memcpy(&m, magnitude + round, sizeof m);
    std::memcpy(&r, re + round, sizeof r);
    std::memcpy(&i, im + round, sizeof i);
    local += m;
    total_re += r;
    total_im += i;
  }
  for (std::size_t lane = 0; whole + lane < n; ++lane) {
    local[lane] += magnitude[whole + lane];
    total_re[lane] += re[whole + lane];
    total_im[lane] += im[whole + lane];
  }
  sums = {local, total_re, total_im};
}

// The loops on each vector path (docs/engine.md, vector paths): every operation is elementwise
// and this file, as the engine, is compiled with -ffp-contract=off, so each path rounds as the
// baseline does and the bonds are the same bits on all of them.
#define SPINSHEAR_BOND_LOOPS(suffix, target)                                                     \
  template <bool Sized>                                                                          \
  target void listed_bonds_##suffix(const Particles& p, const LeesEdwardsBox& box, double delta, \
                                    double cutoff, const BondPairs& pairs, double* bond_re,      \
                                    double* bond_im, double* weight) {                           \
    listed_bonds_body<Sized>(p, box, delta, cutoff, pairs, bond_re, bond_im, weight);            \
  }                                                                                              \
  target std::size_t disk_order_##suffix(std::size_t n, double* re, double* im, double* count) { \
    return disk_order_body(n, re, im, count);                                                    \
  }                                                                                              \
  target void lane_sums_##suffix(std::size_t n, const double* re, const double* im,              \
                                 const double* magnitude, LaneSums& sums) {                      \
    lane_sums_body(n, re, im, magnitude, sums);                                                  \
  }
SPINSHEAR_FOR_EACH_VECTOR_PATH(SPINSHEAR_BOND_LOOPS)
#undef SPINSHEAR_BOND_LOOPS

template <bool Sized>
void listed_bonds(VectorPath path, const Particles& p, const LeesEdwardsBox& box, double delta,
                  double cutoff, const BondPairs& pairs, double* bond_re, double* bond_im,
                  double* weight) {
#if defined(__x86_64__)
  if (path == VectorPath::avx512)
    return listed_bonds_avx512<Sized>(p, box, delta, cutoff, pairs, bond_re, bond_im, weight);
  if (path == VectorPath::avx2)
    return listed_bonds_avx2<Sized>(p, box, delta, cutoff, pairs, bond_re, bond_im, weight);
#endif
  (void)path;
  listed_bonds_baseline<Sized>(p, box, delta, cutoff, pairs, bond_re, bond_im, weight);
}

std::size_t disk_order(VectorPath path, std::size_t n, double* re, double* im, double* count) {
#if defined(__x86_64__)
  if (path == VectorPath::avx512) return disk_order_avx512(n, re, im, count);
  if (path == VectorPath::avx2) return disk_order_avx2(n, re, im, count);
#endif
  (void)path;
  return disk_order_baseline(n, re, im, count);
}

void lane_sums(VectorPath path, std::size_t n, const double* re, const double* im,
               const double* magnitude, LaneSums& sums) {
#if defined(__x86_64__)
  if (path == VectorPath::avx512) return lane_sums_avx512(n, re, im, magnitude, sums);
  if (path == VectorPath::avx2) return lane_sums_avx2(n, re, im, magnitude, sums);
#endif
  (void)path;
  lane_sums_baseline(n, re, im, magnitude, sums);
}

}  // namespace

// §6: ψ6 per disk from the bonds to its neighbours within kBondCutoff, under the Lees–Edwards
// minimum image, over the pairs of a list kept between samples (bond_pairs.hpp). Its pairs come
// in one order whenever it was built, so the sums are those of the state alone.
BondOrder bond_order(const Simulation& simulation) {
  return bond_order(simulation.particles(), simulation.box(), simulation.offset(),
                    simulation.vector_path());
}

BondOrder bond_order(const Particles& p, const LeesEdwardsBox& box, double delta, VectorPath path) {
  const std::size_t n = p.size();
  if (n == 0) return {};
  const bool sized = !p.monodisperse();
  // Three cells of the largest pair's cutoff across the box.
  const double reach = sized ? p.max_radius() / kRadius : 1.0;
  const double cutoff = std::min(kBondCutoff, box.length() / (3.0 * reach) * (1.0 - 1e-9));
  BondPairs& pairs = thread_bond_pairs();
  pairs.update(p, box, delta, cutoff * reach);
  thread_local std::vector<double> bond_re, bond_im, weight;
  const std::size_t listed = pairs.partner().size();
  bond_re.resize(listed);
  bond_im.resize(listed);
  weight.resize(listed);
  if (sized)
    listed_bonds<true>(path, p, box, delta, cutoff, pairs, bond_re.data(), bond_im.data(),
                       weight.data());
  else
    listed_bonds<false>(path, p, box, delta, cutoff, pairs, bond_re.data(), bond_im.data(),
                        weight.data());
  // By id; kept between samples.
  thread_local std::vector<double> sum_re, sum_im, bonds;
  sum_re.assign(n, 0.0);
  sum_im.assign(n, 0.0);
  bonds.assign(n, 0.0);
  bond_sums(n, pairs, bond_re.data(), bond_im.data(), weight.data(), sum_re.data(), sum_im.data(),
            bonds.data());
  const std::size_t crystalline = disk_order(path, n, sum_re.data(), sum_im.data(), bonds.data());
  LaneSums sums;
  lane_sums(path, n, sum_re.data(), sum_im.data(), bonds.data(), sums);
  BondOrder order;
  double total_re = 0, total_im = 0;
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    order.local += sums.local[lane];
    total_re += sums.re[lane];
    total_im += sums.im[lane];
  }
  order.crystalline_fraction = static_cast<double>(crystalline);
  const double particles = static_cast<double>(n);
  order.local /= particles;
  order.global = std::sqrt(total_re * total_re + total_im * total_im) / particles;
  order.crystalline_fraction /= particles;
  return order;
}

}  // namespace spinshear::engine
