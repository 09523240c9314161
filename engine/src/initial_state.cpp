#include "spinshear/engine/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "relaxation.hpp"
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

constexpr double kInflatedRadius = 1.003 * kRadius;
constexpr std::uint64_t kMonteCarloSweeps = 50;
constexpr std::uint64_t kMaxInflationIterations = 100'000;

// Soft inflation: FIRE minimisation of Σ ½ (2a' − r)² over pairs closer than 2a', with
// a' = 1.003 a. It stops when no pair is closer than 2a' — so none is closer than 2a with
// room to spare — and fails above jamming, where no such state is reachable.
// Returns the iterations used, or 0 when the packing stays jammed.
std::uint64_t inflate(const Scene& scene, Particles& p) {
  const LeesEdwardsBox box(scene.box, 0.0, 1.0);
  NeighbourList list(2.0 * kInflatedRadius, 0.5);
  list.build(p, box, 0.0, 0);
  const std::vector<double> radii(p.size(), kInflatedRadius);
  return fire_relax(scene.box, p, radii, 0.0, kMaxInflationIterations, list,
                    [&] { list.build(p, box, 0.0, 0); });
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
  auto text = [](double value) { return ParameterSpec::number(value, 4); };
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
  HardDiskGrid grid(length, 2.0 * kRadius, n);
  for (std::uint32_t i = 0; i < n; ++i) grid.insert(i, p.x[i], p.y[i]);
  constexpr double contact_sq = 4.0 * kRadius * kRadius;
  hard_disk_sweeps(p, length, grid, random, kMonteCarloSweeps,
                   [](std::uint32_t, std::uint32_t) { return contact_sq; });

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
