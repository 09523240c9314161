#include "spinshear/engine/bond_order.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bond_pairs.hpp"
#include "spinshear/engine/simulation.hpp"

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
void listed_bonds(const Particles& p, const LeesEdwardsBox& box, double delta, double cutoff,
                  const BondPairs& pairs, double* __restrict bond_re, double* __restrict bond_im,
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
}  // namespace

// §6: ψ6 per disk from the bonds to its neighbours within kBondCutoff, under the Lees–Edwards
// minimum image, over the pairs of a list kept between samples (bond_pairs.hpp). Its pairs come
// in one order whenever it was built, so the sums are those of the state alone.
BondOrder bond_order(const Simulation& simulation) {
  const Particles& p = simulation.particles();
  const std::size_t n = p.size();
  BondOrder order;
  if (n == 0) return order;
  const LeesEdwardsBox& box = simulation.box();
  const bool sized = !p.monodisperse();
  // Three cells of the largest pair's cutoff across the box.
  const double reach = sized ? p.max_radius() / kRadius : 1.0;
  const double cutoff = std::min(kBondCutoff, box.length() / (3.0 * reach) * (1.0 - 1e-9));
  const double delta = simulation.offset();
  BondPairs& pairs = thread_bond_pairs();
  pairs.update(p, box, delta, cutoff * reach);
  // By id; kept between samples.
  thread_local std::vector<double> sum_re, sum_im, bonds;
  sum_re.assign(n, 0.0);
  sum_im.assign(n, 0.0);
  bonds.assign(n, 0.0);
  double* const re = sum_re.data();
  double* const im = sum_im.data();
  double* const count = bonds.data();
  thread_local std::vector<double> bond_re, bond_im, weight;
  const std::size_t listed = pairs.partner().size();
  bond_re.resize(listed);
  bond_im.resize(listed);
  weight.resize(listed);
  if (sized)
    listed_bonds<true>(p, box, delta, cutoff, pairs, bond_re.data(), bond_im.data(), weight.data());
  else
    listed_bonds<false>(p, box, delta, cutoff, pairs, bond_re.data(), bond_im.data(),
                        weight.data());
  bond_sums(n, pairs, bond_re.data(), bond_im.data(), weight.data(), re, im, count);
  // Without branches: a disk without bonds has ψ = 0 and adds nothing.
  double total_re = 0, total_im = 0, local = 0, crystalline = 0;
#pragma omp simd reduction(+ : total_re, total_im, local, crystalline)
  for (std::size_t k = 0; k < n; ++k) {
    // Divided by at least six: a disk with one or two neighbours is not "perfectly ordered".
    const double inverse = 1.0 / std::max(count[k], 6.0);
    const double psi_re = re[k] * inverse, psi_im = im[k] * inverse;
    // |ψ| as a square root: std::abs calls hypot, which costs more than the pass.
    const double magnitude = std::sqrt(psi_re * psi_re + psi_im * psi_im);
    local += magnitude;
    total_re += psi_re;
    total_im += psi_im;
    crystalline += magnitude > kCrystallineOrder ? 1.0 : 0.0;
  }
  order.local = local;
  const double particles = static_cast<double>(n);
  order.local /= particles;
  order.global = std::sqrt(total_re * total_re + total_im * total_im) / particles;
  order.crystalline_fraction = crystalline / particles;
  return order;
}

}  // namespace spinshear::engine
