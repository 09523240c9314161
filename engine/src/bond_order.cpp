#include "spinshear/engine/bond_order.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine {

// §6: ψ6 per disk from the bonds to its neighbours within kBondCutoff, under the Lees–Edwards
// minimum image; exp(6 i θ) is the same seen from either end of a bond (θ and θ + π). For disks
// of several sizes a bond is shorter than kBondCutoff (r_i + r_j) / 2a (physics.md §12).
BondOrder bond_order(const Simulation& simulation) {
  const Particles& p = simulation.particles();
  const std::size_t n = p.size();
  BondOrder order;
  if (n == 0) return order;
  const LeesEdwardsBox& box = simulation.box();
  const bool sized = !p.monodisperse();
  const double reach = sized ? p.max_radius() / kRadius : 1.0;
  const double cutoff = std::min(kBondCutoff, box.length() / (3.0 * reach) * (1.0 - 1e-9));
  NeighbourList pairs(cutoff * reach, 0.0);
  pairs.build(p, box, simulation.offset(), simulation.step_count());
  std::vector<std::complex<double>> sum(n);
  std::vector<unsigned> neighbours(n, 0);
  const double delta = simulation.offset();
  for (std::size_t k = 0; k < pairs.pair_count(); ++k) {
    const std::uint32_t i = pairs.first()[k], j = pairs.second()[k];
    const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
    const double reach_ij = sized ? cutoff * (p.radius[i] + p.radius[j]) / (2.0 * kRadius) : cutoff;
    if (s.dx * s.dx + s.dy * s.dy >= reach_ij * reach_ij) continue;
    const std::complex<double> bond = std::polar(1.0, 6.0 * std::atan2(s.dy, s.dx));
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

}  // namespace spinshear::engine
