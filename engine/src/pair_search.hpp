#pragma once
// One pass over the pairs of disks closer than a radius, under the Lees–Edwards minimum image
// (physics.md §3), by a cell list made for the pass: nothing is stored per pair. The samples'
// g(r) (measurement.cpp) needs pairs farther apart than the force's list holds (2a + skin),
// once every gr_interval samples, and the list the structure keeps between samples
// (bond_pairs.hpp) is built by this pass.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/particles.hpp"

namespace spinshear::engine::pair_search {

/// The particles sorted into square cells of side at least the radius, rows of cells in turn,
/// so the pairs within the radius lie in neighbouring cells.
struct CellGrid {
  std::size_t cells = 0;             ///< per side, at least 3
  double cell_size = 0;              ///< L / cells
  std::vector<std::uint32_t> start;  ///< cell c holds sorted indices start[c] … start[c+1]−1
  std::vector<std::uint32_t> id;     ///< the particle at each sorted index
  std::vector<double> x, y;          ///< its position
};

/// A stable counting sort of the particles into cells, into `g`, whose arrays are reused: a
/// sample allocates nothing once the first one has run. The side is a little more than the
/// radius, so that a position one rounding off a cell's edge cannot put a pair within the radius
/// out of reach, and a cell is found by a multiplication. `radius` ≤ L/3 · (1 − 1e-9): three
/// cells across the box.
inline void make_grid(CellGrid& g, const Particles& p, double length, double radius,
                      std::vector<std::uint32_t>& cell) {
  const std::size_t n = p.size();
  g.cells = std::max<std::size_t>(
      3, static_cast<std::size_t>(std::floor(length / (radius * (1.0 + 1e-9)))));
  g.cell_size = length / static_cast<double>(g.cells);
  const double per_length = static_cast<double>(g.cells) / length;
  const auto last = static_cast<std::uint32_t>(g.cells - 1);
  cell.resize(n);
  g.start.assign(g.cells * g.cells + 1, 0);
  const double* const x = p.x.data();
  const double* const y = p.y.data();
  std::uint32_t* const index = cell.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t column = std::min(static_cast<std::uint32_t>(x[i] * per_length), last);
    const std::uint32_t row = std::min(static_cast<std::uint32_t>(y[i] * per_length), last);
    index[i] = row * static_cast<std::uint32_t>(g.cells) + column;
  }
  for (std::size_t i = 0; i < n; ++i) ++g.start[index[i] + 1];
  for (std::size_t c = 0; c < g.cells * g.cells; ++c) g.start[c + 1] += g.start[c];
  g.id.resize(n);
  g.x.resize(n);
  g.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = g.start[index[i]]++;
    g.id[k] = static_cast<std::uint32_t>(i);
    g.x[k] = x[i];
    g.y[k] = y[i];
  }
  // The fill moved every start to the next cell's: move them back.
  for (std::size_t c = g.cells * g.cells; c > 0; --c) g.start[c] = g.start[c - 1];
  g.start[0] = 0;
}

/// The scratch of one pass, kept per thread between samples.
struct Scratch {
  CellGrid grid;
  std::vector<std::uint32_t> cell;
};
inline Scratch& thread_scratch() {
  thread_local Scratch scratch;
  return scratch;
}

/// Meets every pair of disks in neighbouring cells exactly once, in strips of the sorted arrays:
/// strip(a, begin, end, shift) for the disks b ∈ [begin, end) that a meets at
/// (dx, dy) = (x_b − x_a + shift, y_b − y_a), and imaged(a, begin, end) for those it meets under
/// LeesEdwardsBox::minimum_image at offset `delta`. A cell meets the rest of itself, the cell to
/// its right and the three above it. Away from the sheared boundary, with five cells or more,
/// the image of a neighbouring cell is the same for all its disks (no shift, or ±L where a row
/// wraps), and x_b − x_a + shift is minimum_image's arithmetic, operation for operation, so a
/// pair's r² is bit for bit what a pass over a neighbour list computes (the sign of (dx, dy) may
/// differ); neighbouring cells of a row are one strip where they do not wrap. The top row meets
/// the bottom row displaced by Δ, which spans four columns, under minimum_image, as does every
/// row of a box of three or four cells.
template <class Strip, class Imaged>
void for_each_strip(const CellGrid& g, double length, double delta, Strip&& strip,
                    Imaged&& imaged) {
  const std::size_t cells = g.cells;
  constexpr std::size_t reach = 1;
  auto start = [&](std::size_t row, std::size_t column) { return g.start[row * cells + column]; };
  auto end = [&](std::size_t row, std::size_t column) { return g.start[row * cells + column + 1]; };
  // The columns [first, last] of `row` (first may be negative, last beyond the row: wrapped),
  // each at its fixed image, as strips.
  auto columns = [&](std::uint32_t a, std::size_t row, long first, long last) {
    const long n = static_cast<long>(cells);
    if (first < 0) {
      strip(a, start(row, static_cast<std::size_t>(first + n)), end(row, cells - 1), -length);
      first = 0;
    }
    if (last >= n) {
      strip(a, start(row, 0), end(row, static_cast<std::size_t>(last - n)), length);
      last = n - 1;
    }
    if (first <= last)
      strip(a, start(row, static_cast<std::size_t>(first)),
            end(row, static_cast<std::size_t>(last)), 0.0);
  };
  const long span = static_cast<long>(reach);
  std::vector<std::size_t> neighbours;
  for (std::size_t row = 0; row < cells; ++row) {
    if (cells >= 2 * reach + 3 && row + reach < cells) {
      for (std::size_t column = 0; column < cells; ++column) {
        const long c = static_cast<long>(column);
        for (std::uint32_t a = start(row, column); a < end(row, column); ++a) {
          // This row: the rest of the own cell and the cells to the right, one strip where
          // they do not wrap.
          if (c + span < static_cast<long>(cells)) {
            strip(a, a + 1, end(row, column + reach), 0.0);
          } else {
            strip(a, a + 1, end(row, column), 0.0);
            columns(a, row, c + 1, c + span);
          }
          for (std::size_t up = 1; up <= reach; ++up) columns(a, row + up, c - span, c + span);
        }
      }
      continue;
    }
    for (std::size_t column = 0; column < cells; ++column) {
      const std::size_t own = row * cells + column;
      neighbours.clear();
      auto add = [&](std::size_t r, long c) {
        const long wrapped =
            ((c % static_cast<long>(cells)) + static_cast<long>(cells)) % static_cast<long>(cells);
        const std::size_t cell = r * cells + static_cast<std::size_t>(wrapped);
        if (cell != own &&
            std::find(neighbours.begin(), neighbours.end(), cell) == neighbours.end())
          neighbours.push_back(cell);
      };
      const long here = static_cast<long>(column);
      for (long c = here + 1; c <= here + span; ++c) add(row, c);
      for (std::size_t up = 1; up <= reach; ++up) {
        if (row + up < cells) {
          for (long c = here - span; c <= here + span; ++c) add(row + up, c);
        } else {
          // Across the sheared boundary the bottom rows are seen displaced by Δ.
          const long shift = static_cast<long>(std::floor(-delta / g.cell_size));
          for (long c = here + shift - span; c <= here + shift + span + 1; ++c)
            add(row + up - cells, c);
        }
      }
      for (std::uint32_t a = g.start[own]; a < g.start[own + 1]; ++a) {
        imaged(a, a + 1, g.start[own + 1]);
        for (std::size_t cell : neighbours) imaged(a, g.start[cell], g.start[cell + 1]);
      }
    }
  }
}

}  // namespace spinshear::engine::pair_search
