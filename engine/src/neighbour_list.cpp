#include "spinshear/engine/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spinshear::engine {

namespace {
std::size_t cell_of(double coordinate, double cell_size, std::size_t cells) {
  auto c = static_cast<std::size_t>(coordinate / cell_size);
  return std::min(c, cells - 1);
}

double wrap(double x, double length) {
  x -= length * std::floor(x / length);
  return x >= length ? 0.0 : x;
}
}  // namespace

std::size_t NeighbourList::cells_per_side(double length) const {
  const auto cells = static_cast<std::size_t>(std::floor(length / list_radius()));
  if (cells < 3)
    throw std::invalid_argument(
        "box too small for the neighbour list: L must be at least 3 (2 r_max + skin)");
  return cells;
}

// A stable counting sort by cell, rows of cells in turn: the order of the build's cells.
std::vector<std::uint32_t> NeighbourList::cell_order(const Particles& p,
                                                     const LeesEdwardsBox& box) const {
  const std::size_t n = p.size();
  const std::size_t cells = cells_per_side(box.length());
  const double cell_size = box.length() / static_cast<double>(cells);
  std::vector<std::uint32_t> cell_index(n), start(cells * cells + 1, 0), order(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c =
        cell_of(p.y[i], cell_size, cells) * cells + cell_of(p.x[i], cell_size, cells);
    cell_index[i] = static_cast<std::uint32_t>(c);
    ++start[c + 1];
  }
  for (std::size_t c = 0; c < cells * cells; ++c) start[c + 1] += start[c];
  for (std::size_t i = 0; i < n; ++i) order[start[cell_index[i]]++] = static_cast<std::uint32_t>(i);
  return order;
}

void NeighbourList::build(const Particles& p, const LeesEdwardsBox& box, double delta,
                          std::uint64_t step) {
  const std::size_t n = p.size();
  const double length = box.length();
  const double radius = list_radius();
  const std::size_t cells = cells_per_side(length);
  const double cell_size = length / static_cast<double>(cells);

  // Counting sort of the particles into cells.
  std::vector<std::uint32_t> cell_index(n);
  cell_start_.assign(cells * cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c =
        cell_of(p.y[i], cell_size, cells) * cells + cell_of(p.x[i], cell_size, cells);
    cell_index[i] = static_cast<std::uint32_t>(c);
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < cells * cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      cell_particles_[fill[cell_index[i]]++] = static_cast<std::uint32_t>(i);
  }

  first_.clear();
  second_.clear();
  const double radius_sq = radius * radius;
  // A contact list of disks of several sizes keeps the pairs closer than r_i + r_j + skin.
  const double* radii = per_pair_radius_ && !p.radius.empty() ? p.radius.data() : nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t row = cell_index[i] / cells;
    const std::size_t column = cell_index[i] % cells;
    for (int row_step = -1; row_step <= 1; ++row_step) {
      std::size_t neighbour_row;
      std::size_t centre_column = column;
      // Rows across the sheared boundary are seen displaced by ±Δ: centre the three
      // columns on the image position of particle i (physics.md §3).
      if (row_step == 1 && row == cells - 1) {
        neighbour_row = 0;
        centre_column = cell_of(wrap(p.x[i] - delta, length), cell_size, cells);
      } else if (row_step == -1 && row == 0) {
        neighbour_row = cells - 1;
        centre_column = cell_of(wrap(p.x[i] + delta, length), cell_size, cells);
      } else {
        neighbour_row = static_cast<std::size_t>(static_cast<long>(row) + row_step);
      }
      for (int column_step = -1; column_step <= 1; ++column_step) {
        const std::size_t c =
            neighbour_row * cells +
            (centre_column + cells + static_cast<std::size_t>(column_step + 1) - 1) % cells;
        for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const std::uint32_t j = cell_particles_[k];
          if (j <= i) continue;
          const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
          const double distance_sq = s.dx * s.dx + s.dy * s.dy;
          if (radii != nullptr) {
            const double reach = radii[i] + radii[j] + skin_;
            if (!(distance_sq < reach * reach)) continue;
          } else if (!(distance_sq < radius_sq)) {
            continue;
          }
          first_.push_back(static_cast<std::uint32_t>(i));
          second_.push_back(j);
        }
      }
    }
  }
  displacements_.x.assign(n, 0.0);
  displacements_.y.assign(n, 0.0);
  displacements_.max_sq = 0.0;
  build_step_ = step;
  ++builds_;
}

}  // namespace spinshear::engine
