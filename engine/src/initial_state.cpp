#include "spinshear/engine/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "spinshear/engine/random.hpp"

namespace spinshear::engine {

namespace {

struct Lattice {
  std::size_t rows = 0, columns = 0;
  double min_distance = 0.0;
};

// The densest-spaced hexagon-like lattice of at least n sites in an L × L periodic box
// (even row count, alternate rows shifted by half a spacing).
Lattice best_lattice(std::size_t n, double length) {
  Lattice best;
  for (std::size_t rows = 2; rows <= 2 * n + 2; rows += 2) {
    const std::size_t columns = (n + rows - 1) / rows;
    const double sx = length / static_cast<double>(columns);
    const double sy = length / static_cast<double>(rows);
    const double d = std::min({sx, std::hypot(0.5 * sx, sy), 2.0 * sy});
    if (d > best.min_distance) best = {rows, columns, d};
    if (sy < 0.25 * best.min_distance) break;
  }
  return best;
}

// Uniform cells of side ≥ 2a for the hard-disk moves.
class HardDiskGrid {
 public:
  HardDiskGrid(double length, std::size_t n) : length_(length) {
    cells_ = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(length / (2.0 * kRadius))));
    cell_size_ = length / static_cast<double>(cells_);
    members_.resize(cells_ * cells_);
    cell_of_particle_.resize(n);
  }
  std::size_t cell(double x, double y) const {
    auto cx = std::min(cells_ - 1, static_cast<std::size_t>(x / cell_size_));
    auto cy = std::min(cells_ - 1, static_cast<std::size_t>(y / cell_size_));
    return cy * cells_ + cx;
  }
  void insert(std::uint32_t i, double x, double y) {
    const std::size_t c = cell(x, y);
    members_[c].push_back(i);
    cell_of_particle_[i] = c;
  }
  void move(std::uint32_t i, double x, double y) {
    const std::size_t c = cell(x, y);
    if (c == cell_of_particle_[i]) return;
    auto& old = members_[cell_of_particle_[i]];
    *std::find(old.begin(), old.end(), i) = old.back();
    old.pop_back();
    members_[c].push_back(i);
    cell_of_particle_[i] = c;
  }
  /// Smallest periodic distance² from (x, y) to any other particle within 2a of it.
  template <class Visit>
  void for_neighbours(double x, double y, Visit&& visit) const {
    const std::size_t c = cell(x, y);
    const long cx = static_cast<long>(c % cells_), cy = static_cast<long>(c / cells_);
    const long span = cells_ >= 3 ? 1 : 0;
    const long n = static_cast<long>(cells_);
    for (long oy = -span; oy <= span; ++oy)
      for (long ox = -span; ox <= span; ++ox) {
        const std::size_t nc = static_cast<std::size_t>(((cy + oy + n) % n) * n + (cx + ox + n) % n);
        for (std::uint32_t j : members_[nc]) visit(j);
      }
    if (span == 0) return;
  }
  double periodic(double d) const { return d - length_ * std::round(d / length_); }

 private:
  double length_;
  std::size_t cells_;
  double cell_size_;
  std::vector<std::vector<std::uint32_t>> members_;
  std::vector<std::size_t> cell_of_particle_;
};

double wrap(double x, double length) {
  x -= length * std::floor(x / length);
  return x >= length ? 0.0 : x;
}

}  // namespace

PlacementReport place_disks(const Scene& scene, Particles& p) {
  const std::size_t n = scene.particle_count();
  const double length = scene.box;
  p.resize(n);
  PlacementReport report;

  const Lattice lattice = best_lattice(n, length);
  report.lattice_min_distance = lattice.min_distance;
  Random random(scene.seed, kPlacement);

  // Random vacancies: a random n-subset of the sites, kept in site order for locality.
  std::vector<std::uint32_t> sites(lattice.rows * lattice.columns);
  std::iota(sites.begin(), sites.end(), 0u);
  for (std::size_t k = sites.size() - 1; k > 0; --k) std::swap(sites[k], sites[random.below(k + 1)]);
  sites.resize(n);
  std::sort(sites.begin(), sites.end());
  const double sx = length / static_cast<double>(lattice.columns);
  const double sy = length / static_cast<double>(lattice.rows);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t row = sites[i] / lattice.columns, column = sites[i] % lattice.columns;
    p.x[i] = wrap((static_cast<double>(column) + 0.25 + 0.5 * static_cast<double>(row % 2)) * sx, length);
    p.y[i] = (static_cast<double>(row) + 0.5) * sy;
  }

  HardDiskGrid grid(length, n);
  for (std::uint32_t i = 0; i < n; ++i) grid.insert(i, p.x[i], p.y[i]);

  // Hard-disk Monte Carlo at radius `radius`, which grows to a as space opens up.
  double radius = std::min(kRadius, 0.5 * lattice.min_distance * (1.0 - 1e-12));
  double step = std::clamp(lattice.min_distance - 2.0 * radius, 0.05, 1.0);
  const std::uint64_t min_sweeps = 50;
  const std::uint64_t max_sweeps = std::max<std::uint64_t>(2000, 400'000'000 / std::max<std::size_t>(n, 1));
  std::uint64_t sweep = 0;
  for (; sweep < max_sweeps; ++sweep) {
    if (sweep >= min_sweeps && radius >= kRadius) break;
    std::size_t accepted = 0;
    const double contact_sq = 4.0 * radius * radius;
    for (std::uint32_t i = 0; i < n; ++i) {
      const double nx = wrap(p.x[i] + random.uniform(-step, step), length);
      const double ny = wrap(p.y[i] + random.uniform(-step, step), length);
      bool overlaps = false;
      grid.for_neighbours(nx, ny, [&](std::uint32_t j) {
        if (j == i || overlaps) return;
        const double dx = grid.periodic(p.x[j] - nx), dy = grid.periodic(p.y[j] - ny);
        overlaps = dx * dx + dy * dy < contact_sq;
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
    if (radius < kRadius) {
      double nearest_sq = std::numeric_limits<double>::infinity();
      for (std::uint32_t i = 0; i < n; ++i)
        grid.for_neighbours(p.x[i], p.y[i], [&](std::uint32_t j) {
          if (j <= i) return;
          const double dx = grid.periodic(p.x[j] - p.x[i]), dy = grid.periodic(p.y[j] - p.y[i]);
          nearest_sq = std::min(nearest_sq, dx * dx + dy * dy);
        });
      radius = std::min(kRadius, std::max(radius, 0.5 * std::sqrt(nearest_sq) * (1.0 - 1e-12)));
    }
  }
  if (radius < kRadius)
    throw SceneError("nu", "could not place " + std::to_string(n) + " disks without overlap in a box of " +
                               std::to_string(length) + " a (nu = " + std::to_string(scene.realised_nu()) +
                               ") after " + std::to_string(sweep) +
                               " Monte Carlo sweeps; use a smaller nu or a larger box");
  report.sweeps = sweep;

  double nearest_sq = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < n; ++i)
    grid.for_neighbours(p.x[i], p.y[i], [&](std::uint32_t j) {
      if (j <= i) return;
      const double dx = grid.periodic(p.x[j] - p.x[i]), dy = grid.periodic(p.y[j] - p.y[i]);
      nearest_sq = std::min(nearest_sq, dx * dx + dy * dy);
    });
  report.min_distance = std::sqrt(nearest_sq);
  return report;
}

void assign_velocities(const Scene& scene, Particles& p) {
  const std::size_t n = p.size();
  Random random(scene.seed, kVelocities);
  const double noise = scene.effective_velocity_noise();
  double mean_x = 0.0, mean_y = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] = noise * random.normal();
    p.vy[i] = noise * random.normal();
    mean_x += p.vx[i];
    mean_y += p.vy[i];
  }
  mean_x /= static_cast<double>(n);
  mean_y /= static_cast<double>(n);
  const double half = 0.5 * scene.box;
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] += scene.gamma_dot * (p.y[i] - half) - mean_x;
    p.vy[i] -= mean_y;
    p.omega[i] = -0.5 * scene.gamma_dot;
  }
}

}  // namespace spinshear::engine
