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

#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/random.hpp"

namespace spinshear::engine {

namespace {

constexpr std::uint64_t kMaxIterations = 5'000;  // per compression step
constexpr std::uint64_t kMonteCarloSweeps = 50;

double wrap(double x, double length) {
  x -= length * std::floor(x / length);
  return x >= length ? 0.0 : x;
}

// FIRE minimisation of Σ ½ (R_i + R_j − d)² over the overlapping pairs at the radii R, until
// no pair overlaps by more than `tolerance` (R_i + R_j); returns the iterations used, or 0 when
// the packing stays jammed after `limit` of them.
std::uint64_t relax(double length, Particles& p, const std::vector<double>& radii, double tolerance,
                    std::uint64_t limit) {
  const std::size_t n = p.size();
  const LeesEdwardsBox box(length, 0.0, 1.0);
  Particles disks;
  disks.x = p.x;
  disks.y = p.y;
  disks.radius = radii;
  NeighbourList list = NeighbourList::for_contacts(disks.max_radius(), kPlacementSkin);
  list.build(disks, box, 0.0, 0);
  std::vector<double> vx(n, 0.0), vy(n, 0.0), fx(n, 0.0), fy(n, 0.0);
  double dt = 0.05, alpha = 0.1, drift = 0.0;
  std::uint64_t since_negative = 0;
  for (std::uint64_t iteration = 0; iteration < limit; ++iteration) {
    std::fill(fx.begin(), fx.end(), 0.0);
    std::fill(fy.begin(), fy.end(), 0.0);
    bool overlapping = false;
    for (std::size_t k = 0; k < list.pair_count(); ++k) {
      const std::uint32_t i = list.first()[k], j = list.second()[k];
      const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], 0.0);
      const double r = std::sqrt(s.dx * s.dx + s.dy * s.dy);
      const double contact = radii[i] + radii[j];
      if (r >= contact) continue;
      overlapping = overlapping || contact - r > tolerance * contact;
      const double f = (contact - r) / std::max(r, 1e-12);
      fx[j] += f * s.dx;
      fy[j] += f * s.dy;
      fx[i] -= f * s.dx;
      fy[i] -= f * s.dy;
    }
    if (!overlapping) return iteration + 1;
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
      std::fill(vx.begin(), vx.end(), 0.0);
      std::fill(vy.begin(), vy.end(), 0.0);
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
      if (move > 0.05) {  // no disk jumps further than 0.05 a per iteration
        mx *= 0.05 / move;
        my *= 0.05 / move;
      }
      largest = std::max(largest, std::min(move, 0.05));
      p.x[i] = wrap(p.x[i] + mx, length);
      p.y[i] = wrap(p.y[i] + my, length);
    }
    drift += largest;
    if (2.0 * drift >= list.skin()) {
      disks.x = p.x;
      disks.y = p.y;
      list.build(disks, box, 0.0, 0);
      drift = 0.0;
    }
  }
  return 0;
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

// Uniform cells of side ≥ 2 r_max for the hard-disk moves.
class Grid {
 public:
  Grid(double length, double cell, std::size_t n) : length_(length) {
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
  Grid grid(length, 2.0 * largest, n);
  for (std::uint32_t i = 0; i < n; ++i) grid.insert(i, p.x[i], p.y[i]);
  double step = 0.5 * kRadius;
  for (std::uint64_t sweep = 0; sweep < kMonteCarloSweeps; ++sweep) {
    std::size_t accepted = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const double nx = wrap(p.x[i] + random.uniform(-step, step), length);
      const double ny = wrap(p.y[i] + random.uniform(-step, step), length);
      bool overlaps = false;
      grid.for_neighbours(nx, ny, [&](std::uint32_t j) {
        if (j == i || overlaps) return;
        const double dx = grid.periodic(p.x[j] - nx), dy = grid.periodic(p.y[j] - ny);
        const double contact = p.radius[i] + p.radius[j];
        overlaps = dx * dx + dy * dy < contact * contact;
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
