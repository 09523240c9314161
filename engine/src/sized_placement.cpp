// Placement of disks of several sizes (physics.md §12, docs/engine.md initial states): a soft
// compression of random positions (FIRE at growing radii, up to 1.003 r_i), which gives a
// mixed, disordered packing below jamming (a bidisperse 1:1.4 mixture jams near ν = 0.84);
// where that stays jammed, rows of disks sorted by size (hexagonal bands) that hold them to
// ν ≈ 0.87, demixed, for the warm-up to mix. Then hard-disk Monte Carlo at the radii r_i,
// which never creates an overlap.
#include "sized_placement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "relaxation.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/random.hpp"

namespace spinshear::engine {

namespace {

constexpr std::uint64_t kMaxIterations = 5'000;  // per compression step
constexpr std::uint64_t kMonteCarloSweeps = 50;

// FIRE at the radii R until no pair overlaps by more than `tolerance` (R_i + R_j), on a list of
// its own built from the disks at R; returns the iterations used, or 0 when the packing stays
// jammed after `limit` of them.
std::uint64_t relax(double length, Particles& p, const std::vector<double>& radii, double tolerance,
                    std::uint64_t limit) {
  const LeesEdwardsBox box(length, 0.0, 1.0);
  Particles disks;
  disks.x = p.x;
  disks.y = p.y;
  disks.radius = radii;
  NeighbourList list = NeighbourList::for_contacts(disks.max_radius(), kPlacementSkin);
  list.build(disks, box, 0.0, 0);
  return fire_relax(length, p, radii, tolerance, limit, list, [&] {
    disks.x = p.x;
    disks.y = p.y;
    list.build(disks, box, 0.0, 0);
  });
}

// A soft compression: random positions relaxed at radii that fill ν = 0.5, then grown in
// steps of 0.01 in ν (0.002 above 0.8), each relaxed (FIRE) to overlaps below 1e-3 of the
// contact distance, up to R = 1.003 r_i relaxed to below 0.25 %: no pair overlaps at r_i then.
// Returns the iterations used, or 0 when a step stays jammed (near ν = 0.84 for the mixtures
// tried, docs/engine.md); `reached` is the last ν whose step was relaxed.
std::uint64_t compress(const Scene& scene, Particles& p, double& reached) {
  const double target = kInflation * kInflation * scene.realised_nu();
  std::uint64_t iterations = 0;
  std::vector<double> radii(p.size());
  reached = 0.0;
  for (double nu = std::min(0.5, target);; nu = std::min(nu + (nu < 0.8 ? 0.01 : 0.002), target)) {
    const double scale = kInflation * std::sqrt(nu / target);
    for (std::size_t i = 0; i < p.size(); ++i) radii[i] = scale * p.radius[i];
    const double tolerance = nu >= target ? 0.0025 : 1e-3;
    const std::uint64_t used =
        relax(scene.box, p, radii, tolerance, nu < 0.8 ? kMaxIterations : 2 * kMaxIterations);
    if (used == 0) return 0;
    iterations += used;
    reached = nu / (kInflation * kInflation);  // the ν of the radii r_i this step stands for
    if (nu >= target) return iterations;
  }
}

// Rows of disks sorted by radius, largest first, from y = 0 up: a row of c disks at spacing
// s = L / c ≥ 2 r'_max of its disks; a row above one of the same spacing sits in its hollows
// (shifted by s/2) at the height where the nearest disks just clear at r', any other row a
// full r'_1 + r'_2 higher. A band of rows keeps its column count while the disks' own count
// would exceed it by at most `band_slack` (for continuous sizes: fewer full gaps for a little
// wider spacing). Returns the height the rows need, and places them when it fits in L, the
// slack shared out among the gaps. `scale` multiplies every radius (1: the disks' own).
double rows_of(const Scene& scene, Particles& p, const std::vector<std::uint32_t>& order,
               std::size_t band_slack, bool place, double scale = 1.0) {
  const std::size_t n = p.size();
  const double length = scene.box;
  struct Row {
    std::size_t begin, count, columns;
    double radius, gap;  ///< largest r' of the row; height above the row below
    bool shifted;
  };
  std::vector<Row> rows;
  for (std::size_t k = 0; k < n;) {
    const double radius = scale * kInflation * p.radius[order[k]];
    auto columns = static_cast<std::size_t>(std::floor(length / (2.0 * radius)));
    if (columns < 1) return std::numeric_limits<double>::infinity();
    if (!rows.empty() && columns > rows.back().columns &&
        columns <= rows.back().columns + band_slack)
      columns = rows.back().columns;
    const std::size_t count = std::min(columns, n - k);
    rows.push_back({k, count, columns, radius, 0.0, false});
    k += count;
  }
  double height = 0.0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    Row& row = rows[r];
    const Row& below = rows[(r + rows.size() - 1) % rows.size()];
    const double clear = row.radius + below.radius;
    if (r > 0 && row.columns == below.columns) {
      const double half = 0.5 * length / static_cast<double>(row.columns);
      row.gap = std::sqrt(std::max(0.0, clear * clear - half * half));
      row.shifted = !below.shifted;
    } else {
      row.gap = clear;  // across the wrap or to another spacing: no hollows to sit in
    }
    height += row.gap;
  }
  if (!place || height > length) return height;
  const double stretch = length / height;
  double y = 0.0;
  for (const Row& row : rows) {
    y += row.gap * stretch;
    const double spacing = length / static_cast<double>(row.columns);
    for (std::size_t c = 0; c < row.count; ++c) {
      const std::uint32_t i = order[row.begin + c];
      p.x[i] = wrap((static_cast<double>(c) + (row.shifted ? 0.5 : 0.0)) * spacing, length);
      p.y[i] = wrap(y, length);
    }
  }
  return height;
}

std::vector<std::uint32_t> largest_first(const Particles& p) {
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return p.radius[a] > p.radius[b]; });
  return order;
}

// The least height of the rows over the band slacks tried, and the slack that gives it.
std::pair<double, std::size_t> lowest_rows(const Scene& scene, Particles& p,
                                           const std::vector<std::uint32_t>& order, double scale) {
  std::size_t best = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t slack = 0; slack < 8; ++slack) {
    const double height = rows_of(scene, p, order, slack, false, scale);
    if (height < lowest) {
      lowest = height;
      best = slack;
    }
  }
  return {lowest, best};
}

bool place_in_rows(const Scene& scene, Particles& p) {
  const std::vector<std::uint32_t> order = largest_first(p);
  const auto [lowest, best] = lowest_rows(scene, p, order, 1.0);
  if (lowest > scene.box) return false;
  rows_of(scene, p, order, best, true);
  return true;
}

// The largest ν at which these disks fit in rows in this box: the radii scaled by s fill
// s² ν, and the rows' height grows with s (bisected to 1e-4 in ν).
double rows_reach(const Scene& scene, Particles& p) {
  const std::vector<std::uint32_t> order = largest_first(p);
  const double nu = scene.realised_nu();
  double low = 0.0, high = 1.0;  // in ν / ν_target
  for (int halving = 0; halving < 40 && (high - low) * nu > 1e-4; ++halving) {
    const double mid = 0.5 * (low + high);
    (lowest_rows(scene, p, order, std::sqrt(mid)).first <= scene.box ? low : high) = mid;
  }
  return low * nu;
}

}  // namespace

PlacementReport place_sized_disks(const Scene& scene, Particles& p) {
  const std::size_t n = scene.particle_count();
  const double length = scene.box;
  p.radius = disk_radii(scene.sizes, n, scene.seed);
  p.resize(n);
  PlacementReport report;
  Random random(scene.seed, kPlacement);
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = random.uniform(0.0, length);
    p.y[i] = random.uniform(0.0, length);
  }
  double compressed = 0.0;
  report.inflation_iterations = compress(scene, p, compressed);
  if (report.inflation_iterations == 0 && !place_in_rows(scene, p)) {
    // Name the ν each way reaches (rounded down to 0.001): the user's next try. The
    // compression's depends on the random start, so the bound is approximate.
    const auto down = [](double nu) {
      return ParameterSpec::number(std::floor(1000.0 * nu) / 1000.0, 6);
    };
    const double rows = rows_reach(scene, p);
    throw SceneError("nu", "could not place " + std::to_string(n) + " disks of " +
                               to_string(scene.sizes) + " without overlap in a box of " +
                               ParameterSpec::number(length, 10) +
                               " a (nu = " + ParameterSpec::number(scene.realised_nu(), 6) +
                               "): the compression jams above nu = " + down(compressed) +
                               " and rows sorted by size fit up to nu = " + down(rows) +
                               " in this box; use nu <= about " + down(std::max(compressed, rows)) +
                               " or a larger box");
  }
  report.monte_carlo_sweeps = kMonteCarloSweeps;

  const double largest = p.max_radius();
  HardDiskGrid grid(length, 2.0 * largest, n);
  for (std::uint32_t i = 0; i < n; ++i) grid.insert(i, p.x[i], p.y[i]);
  hard_disk_sweeps(p, length, grid, random, kMonteCarloSweeps,
                   [&p](std::uint32_t i, std::uint32_t j) {
                     const double contact = p.radius[i] + p.radius[j];
                     return contact * contact;
                   });
  // The nearest pair in units of its contact distance, times 2a (≥ 2a: no overlap).
  double nearest = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < n; ++i)
    grid.for_neighbours(p.x[i], p.y[i], [&](std::uint32_t j) {
      if (j <= i) return;
      const double dx = grid.periodic(p.x[j] - p.x[i]), dy = grid.periodic(p.y[j] - p.y[i]);
      nearest = std::min(
          nearest, std::sqrt(dx * dx + dy * dy) * 2.0 * kRadius / (p.radius[i] + p.radius[j]));
    });
  report.min_distance = nearest;
  report.lattice_min_distance = nearest;
  return report;
}

}  // namespace spinshear::engine
