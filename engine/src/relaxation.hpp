#pragma once
// The moves both placements make (the seed's lattice or soft inflation, initial_state.cpp, and
// the compression of disks of several sizes, sized_placement.cpp): FIRE relaxation of overlaps
// (Bitzek et al. 2006), the one minimiser of both, and hard-disk Monte Carlo on a grid of cells,
// which never creates an overlap.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/random.hpp"

namespace spinshear::engine {

/// x wrapped into [0, length) (a value that rounds up to `length` becomes 0).
inline double wrap(double x, double length) {
  x -= length * std::floor(x / length);
  return x >= length ? 0.0 : x;
}

/// FIRE minimisation of Σ ½ (R_i + R_j − d)² over the pairs of `list` closer than R_i + R_j
/// (R = `radii`) in a periodic box of side `length`, moving p's positions, until no pair
/// overlaps by more than `tolerance` (R_i + R_j) (0: until none overlaps). No disk moves more
/// than 0.05 a per iteration; `rebuild` builds `list` again from p's positions once the moves
/// add up to half its skin. Returns the iterations used, or 0 when the packing stays jammed
/// after `limit` of them.
std::uint64_t fire_relax(double length, Particles& p, const std::vector<double>& radii,
                         double tolerance, std::uint64_t limit, const NeighbourList& list,
                         const std::function<void()>& rebuild);

/// Uniform cells of side ≥ `cell` (at least 3 × 3) for the hard-disk moves.
class HardDiskGrid {
 public:
  HardDiskGrid(double length, double cell, std::size_t n) : length_(length) {
    cells_ = std::max<std::size_t>(3, static_cast<std::size_t>(std::floor(length / cell)));
    cell_size_ = length / static_cast<double>(cells_);
    members_.resize(cells_ * cells_);
    cell_of_.resize(n);
  }
  std::size_t cell(double x, double y) const {
    auto cx = std::min(cells_ - 1, static_cast<std::size_t>(x / cell_size_));
    auto cy = std::min(cells_ - 1, static_cast<std::size_t>(y / cell_size_));
    return cy * cells_ + cx;
  }
  void insert(std::uint32_t i, double x, double y) {
    cell_of_[i] = cell(x, y);
    members_[cell_of_[i]].push_back(i);
  }
  void move(std::uint32_t i, double x, double y) {
    const std::size_t c = cell(x, y);
    if (c == cell_of_[i]) return;
    auto& old = members_[cell_of_[i]];
    *std::find(old.begin(), old.end(), i) = old.back();
    old.pop_back();
    members_[c].push_back(i);
    cell_of_[i] = c;
  }
  /// Visits every particle in the 3 × 3 cells around (x, y).
  template <class Visit>
  void for_neighbours(double x, double y, Visit&& visit) const {
    const std::size_t c = cell(x, y);
    const long cx = static_cast<long>(c % cells_), cy = static_cast<long>(c / cells_);
    const long n = static_cast<long>(cells_);
    for (long oy = -1; oy <= 1; ++oy)
      for (long ox = -1; ox <= 1; ++ox)
        for (std::uint32_t j :
             members_[static_cast<std::size_t>(((cy + oy + n) % n) * n + (cx + ox + n) % n)])
          visit(j);
  }
  double periodic(double d) const { return d - length_ * std::round(d / length_); }

 private:
  double length_;
  std::size_t cells_;
  double cell_size_;
  std::vector<std::vector<std::uint32_t>> members_;
  std::vector<std::size_t> cell_of_;
};

/// Hard-disk Monte Carlo on `grid` (which holds p's disks): `sweeps` sweeps that move each disk
/// in turn by a uniform step of up to `step` in x and y (0.5 a at first, then adapted to an
/// acceptance between 0.3 and 0.5, at most a), refused when the disk would come closer to
/// another j than sqrt(contact_sq(i, j)); it never creates an overlap.
template <class ContactSquared>
void hard_disk_sweeps(Particles& p, double length, HardDiskGrid& grid, Random& random,
                      std::uint64_t sweeps, ContactSquared&& contact_sq) {
  const auto n = static_cast<std::uint32_t>(p.size());
  double step = 0.5 * kRadius;
  for (std::uint64_t sweep = 0; sweep < sweeps; ++sweep) {
    std::size_t accepted = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const double nx = wrap(p.x[i] + random.uniform(-step, step), length);
      const double ny = wrap(p.y[i] + random.uniform(-step, step), length);
      bool overlaps = false;
      grid.for_neighbours(nx, ny, [&](std::uint32_t j) {
        if (j == i || overlaps) return;
        const double dx = grid.periodic(p.x[j] - nx), dy = grid.periodic(p.y[j] - ny);
        overlaps = dx * dx + dy * dy < contact_sq(i, j);
      });
      if (overlaps) continue;
      p.x[i] = nx;
      p.y[i] = ny;
      grid.move(i, nx, ny);
      ++accepted;
    }
    const double acceptance = static_cast<double>(accepted) / static_cast<double>(n);
    if (acceptance > 0.5) step = std::min(step * 1.2, kRadius);
    if (acceptance < 0.3) step = std::max(step / 1.2, 1e-6);
  }
}

}  // namespace spinshear::engine
