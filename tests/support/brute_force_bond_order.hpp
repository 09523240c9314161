#pragma once
// O(N²) reference for the structure observables of physics.md §6, written independently of the
// engine's cell pass and bond list: ψ6 of every disk from every pair.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "spinshear/engine/bond_order.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::test_support {

// Every pair under the minimum image, the bond angle by atan2 and exp(6 i θ) by std::polar;
// for disks of several sizes the cutoff of a pair is kBondCutoff (r_i + r_j) / 2a.
inline engine::BondOrder brute_force_bond_order(const engine::Simulation& sim) {
  const engine::Particles& p = sim.particles();
  const std::size_t n = p.size();
  const double reach = p.monodisperse() ? 1.0 : p.max_radius() / engine::kRadius;
  const double cutoff =
      std::min(engine::kBondCutoff, sim.box().length() / (3.0 * reach) * (1.0 - 1e-9));
  std::vector<std::complex<double>> sum(n);
  std::vector<unsigned> neighbours(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const engine::Separation s =
          sim.box().minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], sim.offset());
      const double pair_cutoff =
          p.monodisperse() ? cutoff
                           : cutoff * (p.radius[i] + p.radius[j]) / (2.0 * engine::kRadius);
      if (s.dx * s.dx + s.dy * s.dy >= pair_cutoff * pair_cutoff) continue;
      const std::complex<double> bond = std::polar(1.0, 6.0 * std::atan2(s.dy, s.dx));
      sum[i] += bond;
      sum[j] += bond;
      ++neighbours[i];
      ++neighbours[j];
    }
  engine::BondOrder order;
  std::complex<double> total = 0.0;
  double crystalline = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (neighbours[i] == 0) continue;
    const std::complex<double> psi = sum[i] / static_cast<double>(std::max(neighbours[i], 6u));
    order.local += std::abs(psi);
    total += psi;
    if (std::abs(psi) > engine::kCrystallineOrder) ++crystalline;
  }
  order.local /= static_cast<double>(n);
  order.global = std::abs(total) / static_cast<double>(n);
  order.crystalline_fraction = crystalline / static_cast<double>(n);
  return order;
}

}  // namespace spinshear::test_support
