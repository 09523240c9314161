#include "bond_pairs.hpp"

#include <algorithm>
#include <cmath>

#include "pair_search.hpp"

namespace spinshear::engine {

namespace {
// A box whose list's radius exceeds L/3 is searched pair by pair up to this many disks.
constexpr std::size_t kEveryPairUpTo = 1000;

// The list's radius: the reach and the skin, below L/2 so that a pair has one image within it.
double list_radius(double reach, double skin, double length) {
  return reach + std::min(skin, 0.1 * length);
}
}  // namespace

BondPairs& thread_bond_pairs() {
  thread_local BondPairs pairs(0.3);
  return pairs;
}

void BondPairs::update(const Particles& p, const LeesEdwardsBox& box, double delta, double reach) {
  if (!holds(p, box, delta, reach)) build(p, box, delta, reach);
}

// The test of the header: r + 2 max|ũ| < R (1 − |ε|), with a margin for the rounding of the
// positions' differences.
bool BondPairs::holds(const Particles& p, const LeesEdwardsBox& box, double delta,
                      double reach) const {
  const std::size_t n = p.size();
  const double length = box.length();
  if (builds_ == 0 || n != x_.size() || length != length_ || reach != reach_) return false;
  double shift = delta - delta_;
  shift -= length * std::rint(shift / length);
  const double strain = shift / length, half = 0.5 * length;
  const double* const x = p.x.data();
  const double* const y = p.y.data();
  double largest = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Separation u = box.minimum_image(x[k] - x_[k], y[k] - y_[k], delta);
    const double ux = u.dx - strain * (y_[k] - half);
    largest = std::max(largest, ux * ux + u.dy * u.dy);
  }
  return reach + 2.0 * std::sqrt(largest) < radius_ * (1.0 - std::abs(strain)) * (1.0 - 1e-9);
}

void BondPairs::build(const Particles& p, const LeesEdwardsBox& box, double delta, double reach) {
  const std::size_t n = p.size();
  const double length = box.length();
  reach_ = reach;
  length_ = length;
  delta_ = delta;
  radius_ = list_radius(reach, skin_, length);
  x_ = p.x;
  y_ = p.y;
  ++builds_;
  found_.clear();
  const double radius_sq = radius_ * radius_;
  auto keep = [&](std::uint32_t i, std::uint32_t j) {
    found_.push_back(i < j ? (std::uint64_t{i} << 32) | j : (std::uint64_t{j} << 32) | i);
  };
  // The cells need three across the box: a large box whose reach is near L/3 gives up its skin
  // (and rebuilds at every update) rather than pay for every pair.
  const double widest = length / 3.0 * (1.0 - 1e-9);
  if (radius_ > widest && n > kEveryPairUpTo) radius_ = std::max(reach, widest);
  if (radius_ <= widest || n > kEveryPairUpTo) {
    pair_search::Scratch& scratch = pair_search::thread_scratch();
    pair_search::CellGrid& grid = scratch.grid;
    pair_search::make_grid(grid, p, length, radius_, scratch.cell);
    const double* const gx = grid.x.data();
    const double* const gy = grid.y.data();
    const std::uint32_t* const id = grid.id.data();
    auto strip = [&](std::uint32_t a, std::uint32_t begin, std::uint32_t end, double offset) {
      for (std::uint32_t b = begin; b < end; ++b) {
        const double dx = (gx[b] - gx[a]) + offset, dy = gy[b] - gy[a];
        if (dx * dx + dy * dy < radius_sq) keep(id[a], id[b]);
      }
    };
    auto imaged = [&](std::uint32_t a, std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t b = begin; b < end; ++b) {
        const Separation s = box.minimum_image(gx[b] - gx[a], gy[b] - gy[a], delta);
        if (s.dx * s.dx + s.dy * s.dy < radius_sq) keep(id[a], id[b]);
      }
    };
    pair_search::for_each_strip(grid, length, delta, strip, imaged);
  } else {
    // A box too small for three cells of the list's radius, with few disks: every pair.
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = i + 1; j < n; ++j) {
        const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
        if (s.dx * s.dx + s.dy * s.dy < radius_sq) keep(i, j);
      }
  }
  // Rows in one order for any build, (i, j) ascending: a counting sort on j, then a stable one
  // on i, whose counts are the rows' starts.
  const std::size_t pairs = found_.size();
  count_.assign(n + 1, 0);
  for (const std::uint64_t pair : found_) ++count_[(pair & 0xffffffffu) + 1];
  for (std::size_t i = 0; i < n; ++i) count_[i + 1] += count_[i];
  by_second_.resize(pairs);
  for (const std::uint64_t pair : found_) by_second_[count_[pair & 0xffffffffu]++] = pair;
  start_.assign(n + 1, 0);
  for (const std::uint64_t pair : by_second_) ++start_[(pair >> 32) + 1];
  for (std::size_t i = 0; i < n; ++i) start_[i + 1] += start_[i];
  count_.assign(start_.begin(), start_.end() - 1);
  partner_.resize(pairs);
  first_.resize(pairs);
  for (const std::uint64_t pair : by_second_) {
    const std::uint32_t k = count_[pair >> 32]++;
    partner_[k] = static_cast<std::uint32_t>(pair & 0xffffffffu);
    first_[k] = static_cast<std::uint32_t>(pair >> 32);
  }
}

}  // namespace spinshear::engine
