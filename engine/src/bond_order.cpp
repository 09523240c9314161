#include "spinshear/engine/bond_order.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "pair_search.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine {

namespace {
// exp(6 i θ) of the bond (dx, dy) without trigonometry: z⁶ / |z|⁶ with z = dx + i dy, the same
// seen from either end of the bond (θ and θ + π: (−z)⁶ = z⁶); 1 for z = 0, as atan2(0, 0) = 0.
// One implementation for the disks of one size and of several.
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

// §6 for disks of several sizes (physics.md §12): a bond is shorter than kBondCutoff
// (r_i + r_j) / 2a, so the pairs come from a neighbour list at the largest such reach.
BondOrder sized_bond_order(const Simulation& simulation) {
  const Particles& p = simulation.particles();
  const std::size_t n = p.size();
  BondOrder order;
  if (n == 0) return order;
  const LeesEdwardsBox& box = simulation.box();
  const double reach = p.max_radius() / kRadius;
  const double cutoff = std::min(kBondCutoff, box.length() / (3.0 * reach) * (1.0 - 1e-9));
  NeighbourList pairs(cutoff * reach, 0.0);
  pairs.build(p, box, simulation.offset(), simulation.step_count());
  std::vector<std::complex<double>> sum(n);
  std::vector<unsigned> neighbours(n, 0);
  const double delta = simulation.offset();
  for (std::size_t k = 0; k < pairs.pair_count(); ++k) {
    const std::uint32_t i = pairs.first()[k], j = pairs.second()[k];
    const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
    const double reach_ij = cutoff * (p.radius[i] + p.radius[j]) / (2.0 * kRadius);
    const double r_sq = s.dx * s.dx + s.dy * s.dy;
    if (r_sq >= reach_ij * reach_ij) continue;
    const Bond b = sixfold(s.dx, s.dy, r_sq);
    const std::complex<double> bond(b.re, b.im);
    sum[i] += bond;
    sum[j] += bond;
    ++neighbours[i];
    ++neighbours[j];
  }
  std::complex<double> total = 0.0;
  std::size_t crystalline = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (neighbours[i] == 0) continue;
    // Divided by at least six: a disk with one or two neighbours is not "perfectly ordered".
    const std::complex<double> psi = sum[i] / static_cast<double>(std::max(neighbours[i], 6u));
    const double magnitude = std::abs(psi);
    order.local += magnitude;
    total += psi;
    if (magnitude > kCrystallineOrder) ++crystalline;
  }
  const double count = static_cast<double>(n);
  order.local /= count;
  order.global = std::abs(total) / count;
  order.crystalline_fraction = static_cast<double>(crystalline) / count;
  return order;
}
}  // namespace

// §6: ψ6 per disk from the bonds to its neighbours within kBondCutoff, under the Lees–Edwards
// minimum image, by one cell pass over the pairs (pair_search.hpp). A candidate beyond the
// cutoff adds exactly zero, so every disk's sums are those of its bonds.
BondOrder bond_order(const Simulation& simulation) {
  const Particles& p = simulation.particles();
  const std::size_t n = p.size();
  BondOrder order;
  if (n == 0) return order;
  if (!p.monodisperse()) return sized_bond_order(simulation);
  const LeesEdwardsBox& box = simulation.box();
  const double cutoff = std::min(kBondCutoff, box.length() / 3.0 * (1.0 - 1e-9));
  const double cutoff_sq = cutoff * cutoff;
  pair_search::Scratch& scratch = pair_search::thread_scratch();
  pair_search::CellGrid& grid = scratch.grid;
  pair_search::make_grid(grid, p, box.length(), cutoff, scratch.cell);
  // By sorted index; kept, as the grid, between samples.
  thread_local std::vector<double> sum_re, sum_im, bonds;
  sum_re.assign(n, 0.0);
  sum_im.assign(n, 0.0);
  bonds.assign(n, 0.0);
  const double* const x = grid.x.data();
  const double* const y = grid.y.data();
  double* const re = sum_re.data();
  double* const im = sum_im.data();
  double* const count = bonds.data();
  auto strip = [&](std::uint32_t a, std::uint32_t begin, std::uint32_t end, double shift) {
    const double xa = x[a], ya = y[a];
    double own_re = 0, own_im = 0, own_count = 0;
    for (std::uint32_t b = begin; b < end; ++b) {
      const double dx = (x[b] - xa) + shift, dy = y[b] - ya;
      const double r_sq = dx * dx + dy * dy;
      if (!(r_sq < cutoff_sq)) continue;
      const Bond bond = sixfold(dx, dy, r_sq);
      own_re += bond.re;
      own_im += bond.im;
      own_count += 1.0;
      re[b] += bond.re;
      im[b] += bond.im;
      count[b] += 1.0;
    }
    re[a] += own_re;
    im[a] += own_im;
    count[a] += own_count;
  };
  const double delta = simulation.offset();
  auto imaged = [&](std::uint32_t a, std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t b = begin; b < end; ++b) {
      const Separation s = box.minimum_image(x[b] - x[a], y[b] - y[a], delta);
      const double r_sq = s.dx * s.dx + s.dy * s.dy;
      if (!(r_sq < cutoff_sq)) continue;
      const Bond bond = sixfold(s.dx, s.dy, r_sq);
      re[a] += bond.re;
      im[a] += bond.im;
      count[a] += 1.0;
      re[b] += bond.re;
      im[b] += bond.im;
      count[b] += 1.0;
    }
  };
  pair_search::for_each_strip(grid, box.length(), delta, strip, imaged);
  // Without branches: a disk without bonds has ψ = 0 and adds nothing.
  double total_re = 0, total_im = 0, local = 0, crystalline = 0;
#pragma omp simd reduction(+ : total_re, total_im, local, crystalline)
  for (std::size_t k = 0; k < n; ++k) {
    // Divided by at least six: a disk with one or two neighbours is not "perfectly ordered".
    const double divisor = std::max(count[k], 6.0);
    const double psi_re = re[k] / divisor, psi_im = im[k] / divisor;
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
