#include "spinshear/engine/initial_state.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "sized_placement.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/random.hpp"

namespace spinshear::engine {

namespace {

struct Lattice {
  std::size_t rows = 0, columns = 0;
  double min_distance = 0.0;
};

// Hexagon-like lattices of at least n sites in an L × L periodic box (even row count,
// alternate rows shifted by half a spacing), widest nearest distance first.
std::vector<Lattice> candidate_lattices(std::size_t n, double length) {
  std::vector<Lattice> lattices;
  for (std::size_t rows = 2; rows <= 2 * n + 2; rows += 2) {
    const std::size_t columns = (n + rows - 1) / rows;
    const double sx = length / static_cast<double>(columns);
    const double sy = length / static_cast<double>(rows);
    const double d = std::min({sx, std::hypot(0.5 * sx, sy), 2.0 * sy});
    lattices.push_back({rows, columns, d});
    if (sy < 0.5 * kRadius) break;
  }
  std::sort(lattices.begin(), lattices.end(),
            [](const Lattice& a, const Lattice& b) { return a.min_distance > b.min_distance; });
  return lattices;
}

// Uniform cells of side ≥ 2a for the hard-disk moves.
class HardDiskGrid {
 public:
  HardDiskGrid(double length, std::size_t n) : length_(length) {
    cells_ =
        std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(length / (2.0 * kRadius))));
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
  /// Visits every particle in the 3 × 3 cells around (x, y).
  template <class Visit>
  void for_neighbours(double x, double y, Visit&& visit) const {
    const std::size_t c = cell(x, y);
    const long cx = static_cast<long>(c % cells_), cy = static_cast<long>(c / cells_);
    const long n = static_cast<long>(cells_);  // ≥ 4 since L ≥ 8a
    for (long oy = -1; oy <= 1; ++oy)
      for (long ox = -1; ox <= 1; ++ox) {
        const std::size_t nc =
            static_cast<std::size_t>(((cy + oy + n) % n) * n + (cx + ox + n) % n);
        for (std::uint32_t j : members_[nc]) visit(j);
      }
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

constexpr double kInflatedRadius = 1.003 * kRadius;
constexpr std::uint64_t kMonteCarloSweeps = 50;
constexpr std::uint64_t kMaxInflationIterations = 100'000;

// Soft inflation: FIRE minimisation of Σ ½ (2a' − r)² over pairs closer than 2a', with
// a' = 1.003 a. It stops when no pair is closer than 2a' — so none is closer than 2a with
// room to spare — and fails above jamming, where no such state is reachable.
// Returns the iterations used, or 0 when the packing stays jammed.
std::uint64_t inflate(const Scene& scene, Particles& p) {
  const std::size_t n = p.size();
  const LeesEdwardsBox box(scene.box, 0.0, 1.0);
  const double contact = 2.0 * kInflatedRadius;
  NeighbourList list(contact, 0.5);
  list.build(p, box, 0.0, 0);
  std::vector<double> storage(4 * n, 0.0);  // one block: GCC 12 misreads four at -O3
  double* vx = storage.data();
  double* vy = vx + n;
  double* fx = vy + n;
  double* fy = fx + n;
  double dt = 0.05, alpha = 0.1, drift = 0.0;
  std::uint64_t since_negative = 0;
  for (std::uint64_t iteration = 0; iteration < kMaxInflationIterations; ++iteration) {
    std::fill(fx, fx + 2 * n, 0.0);
    bool overlapping = false;
    for (std::size_t k = 0; k < list.pair_count(); ++k) {
      const std::uint32_t i = list.first()[k], j = list.second()[k];
      const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], 0.0);
      const double r = std::sqrt(s.dx * s.dx + s.dy * s.dy);
      if (r >= contact) continue;
      overlapping = true;
      const double f = (contact - r) / std::max(r, 1e-12);
      fx[j] += f * s.dx;
      fy[j] += f * s.dy;
      fx[i] -= f * s.dx;
      fy[i] -= f * s.dy;
    }
    if (!overlapping) return iteration + 1;
    // FIRE (Bitzek et al. 2006): mix the velocity towards the force, reset when going uphill.
    double power = 0, v_norm = 0, f_norm = 0;
    for (std::size_t i = 0; i < n; ++i) {
      power += fx[i] * vx[i] + fy[i] * vy[i];
      v_norm += vx[i] * vx[i] + vy[i] * vy[i];
      f_norm += fx[i] * fx[i] + fy[i] * fy[i];
    }
    v_norm = std::sqrt(v_norm);
    f_norm = std::sqrt(f_norm);
    if (power > 0) {
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] = (1 - alpha) * vx[i] + alpha * v_norm * fx[i] / f_norm;
        vy[i] = (1 - alpha) * vy[i] + alpha * v_norm * fy[i] / f_norm;
      }
      if (++since_negative > 5) {
        dt = std::min(dt * 1.1, 0.5);
        alpha *= 0.99;
      }
    } else {
      std::fill(vx, vx + 2 * n, 0.0);
      dt *= 0.5;
      alpha = 0.1;
      since_negative = 0;
    }
    double largest = 0;
    for (std::size_t i = 0; i < n; ++i) {
      vx[i] += fx[i] * dt;
      vy[i] += fy[i] * dt;
      double mx = vx[i] * dt, my = vy[i] * dt;
      const double move = std::hypot(mx, my);
      if (move > 0.05) {  // no particle jumps further than 0.05 a per iteration
        mx *= 0.05 / move;
        my *= 0.05 / move;
      }
      largest = std::max(largest, std::min(move, 0.05));
      p.x[i] = wrap(p.x[i] + mx, scene.box);
      p.y[i] = wrap(p.y[i] + my, scene.box);
    }
    drift += largest;
    if (2.0 * drift >= list.skin()) {
      list.build(p, box, 0.0, 0);
      drift = 0.0;
    }
  }
  return 0;
}

}  // namespace

namespace {

// What a failed placement tells the user, from the lattices themselves: a box where a lattice
// holds the disks of this nu apart (placement is then certain), and the densest nu this box
// holds on a lattice.
std::string placement_hint(const Scene& scene) {
  auto fits = [](std::size_t n, double length) {
    return n >= 2 && candidate_lattices(n, length).front().min_distance >= 2.0 * kInflatedRadius;
  };
  // std::to_chars's general format is printf's %.4g; the engine links no formatting library.
  auto text = [](double value) {
    char t[32];
    const auto end = std::to_chars(t, t + sizeof t, value, std::chars_format::general, 4).ptr;
    return std::string(t, end);
  };
  std::string hint;
  for (double length = std::ceil(scene.box); length <= std::max(8.0 * scene.box, 400.0);
       length += 1.0) {
    Scene larger = scene;
    larger.box = length;
    if (fits(larger.particle_count(), length)) {
      hint = "nu = " + text(scene.nu) + " fits a lattice at L = " + text(length) + " a";
      break;
    }
  }
  if (hint.empty())
    hint = "no box up to L = " + text(std::max(8.0 * scene.box, 400.0)) +
           " a holds nu = " + text(scene.nu) + " on a lattice";
  std::size_t n = scene.particle_count();
  while (n > 2 && !fits(n, scene.box)) --n;
  if (fits(n, scene.box))
    hint += "; this box holds up to nu = " +
            text(static_cast<double>(n) * M_PI * kRadius * kRadius / (scene.box * scene.box));
  return hint;
}

}  // namespace

PlacementReport place_disks(const Scene& scene, Particles& p) {
  if (!scene.sizes.monodisperse()) return place_sized_disks(scene, p);
  const std::size_t n = scene.particle_count();
  const double length = scene.box;
  p.resize(n);
  PlacementReport report;

  const std::vector<Lattice> lattices = candidate_lattices(n, length);
  report.lattice_min_distance = lattices.front().min_distance;
  Random random(scene.seed, kPlacement);

  // Random vacancies: a random n-subset of the sites, kept in site order for locality.
  auto place_on = [&](const Lattice& lattice) {
    std::vector<std::uint32_t> sites(lattice.rows * lattice.columns);
    std::iota(sites.begin(), sites.end(), 0u);
    for (std::size_t k = sites.size() - 1; k > 0; --k)
      std::swap(sites[k], sites[random.below(k + 1)]);
    sites.resize(n);
    std::sort(sites.begin(), sites.end());
    const double sx = length / static_cast<double>(lattice.columns);
    const double sy = length / static_cast<double>(lattice.rows);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t row = sites[i] / lattice.columns, column = sites[i] % lattice.columns;
      p.x[i] = wrap((static_cast<double>(column) + 0.25 + 0.5 * static_cast<double>(row % 2)) * sx,
                    length);
      p.y[i] = (static_cast<double>(row) + 0.5) * sy;
    }
  };
  place_on(lattices.front());
  // A lattice too tight for radius a (or with taut rows) is opened by soft inflation; a
  // strained crystal may stay jammed where another lattice or a disordered packing relaxes.
  if (lattices.front().min_distance < 2.0 * kInflatedRadius) {
    constexpr std::size_t kLatticeAttempts = 4, kRandomAttempts = 2;
    for (std::size_t attempt = 0; attempt < kLatticeAttempts + kRandomAttempts; ++attempt) {
      if (attempt > 0 && attempt < kLatticeAttempts && attempt < lattices.size()) {
        place_on(lattices[attempt]);
      } else if (attempt >= kLatticeAttempts) {
        for (std::size_t i = 0; i < n; ++i) {
          p.x[i] = random.uniform(0.0, length);
          p.y[i] = random.uniform(0.0, length);
        }
      } else if (attempt > 0) {
        continue;
      }
      report.inflation_iterations = inflate(scene, p);
      if (report.inflation_iterations > 0) break;
    }
    if (report.inflation_iterations == 0)
      throw SceneError(
          "nu", "could not place " + std::to_string(n) + " disks without overlap in a box of " +
                    std::to_string(length) + " a (nu = " + std::to_string(scene.realised_nu()) +
                    "): neither a lattice nor a random packing unjams at this size; use a " +
                    "smaller nu or a larger box (" + placement_hint(scene) + ")");
  }
  report.monte_carlo_sweeps = kMonteCarloSweeps;

  // Hard-disk Monte Carlo at radius a melts the lattice; it never creates an overlap.
  HardDiskGrid grid(length, n);
  for (std::uint32_t i = 0; i < n; ++i) grid.insert(i, p.x[i], p.y[i]);
  double step = 0.5 * kRadius;
  const double contact_sq = 4.0 * kRadius * kRadius;
  for (std::uint64_t sweep = 0; sweep < kMonteCarloSweeps; ++sweep) {
    std::size_t accepted = 0;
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
  }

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
  if (!p.monodisperse()) {  // zero peculiar momentum: the mass-weighted mean
    double mass = 0.0;
    mean_x = mean_y = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      mass += p.mass_of(i);
      mean_x += p.mass_of(i) * p.vx[i];
      mean_y += p.mass_of(i) * p.vy[i];
    }
    mean_x /= mass;
    mean_y /= mass;
  }
  const double half = 0.5 * scene.box;
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] += scene.gamma_dot * (p.y[i] - half) - mean_x;
    p.vy[i] -= mean_y;
    p.omega[i] = -0.5 * scene.gamma_dot;
  }
}

}  // namespace spinshear::engine
