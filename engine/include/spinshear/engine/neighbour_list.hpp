#pragma once
// Verlet pair list built from a cell list under Lees–Edwards boundaries.
//
// Rebuild criterion (stays correct under the sheared images): with P_i the peculiar
// displacement of particle i since the build (displacement minus the affine drift
// γ̇ (y − L/2) Δt of each step) and Pmax its running maximum over particles and steps,
// the separation of any pair changes by at most 2 Pmax + γ̇ t (r_guard + 4 Pmax), where
// t is the time since the build. So every pair closer than r_guard is in the list while
// that bound is below the skin. Plain Verlet (γ̇ = 0) is the special case.
#include <cmath>
#include <cstdint>
#include <vector>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/particles.hpp"

namespace spinshear::engine {

class NeighbourList {
 public:
  NeighbourList() = default;
  NeighbourList(double guard_radius, double skin) : guard_radius_(guard_radius), skin_(skin) {}

  /// All pairs (i < j) closer than guard + skin at offset `delta`; resets displacements.
  void build(const Particles& particles, const LeesEdwardsBox& box, double delta,
             std::uint64_t step);

  /// The particles in the order of the list's cells (row by row, stable within a cell): the
  /// storage index each new position takes its particle from.
  std::vector<std::uint32_t> cell_order(const Particles& particles,
                                        const LeesEdwardsBox& box) const;

  /// True when a pair closer than the guard radius could be missing.
  bool needs_rebuild(const LeesEdwardsBox& box, std::uint64_t step) const {
    const double elapsed = box.dt() * static_cast<double>(step - build_step_);
    const double p = std::sqrt(max_peculiar_sq_);
    return 2.0 * p + box.gamma_dot() * elapsed * (guard_radius_ + 4.0 * p) >= skin_;
  }

  double guard_radius() const { return guard_radius_; }
  double skin() const { return skin_; }
  double list_radius() const { return guard_radius_ + skin_; }
  std::size_t pair_count() const { return first.size(); }
  std::uint64_t build_step() const { return build_step_; }
  std::uint64_t builds() const { return builds_; }
  /// Bytes held by the list's arrays (pairs, displacements, cells).
  std::size_t memory_bytes() const {
    return (first.capacity() + second.capacity() + cell_start_.capacity() +
            cell_particles_.capacity()) *
               sizeof(std::uint32_t) +
           (peculiar_dx.capacity() + peculiar_dy.capacity()) * sizeof(double);
  }

  std::vector<std::uint32_t> first, second;      ///< the pairs, first < second
  std::vector<double> peculiar_dx, peculiar_dy;  ///< P_i since the last build
  double max_peculiar_sq_ = 0.0;                 ///< running max of |P_i|²

  // Exact state for checkpoints.
  std::uint64_t build_step_ = 0;
  std::uint64_t builds_ = 0;

 private:
  std::size_t cells_per_side(double length) const;
  double guard_radius_ = 2.0;
  double skin_ = 0.3;
  std::vector<std::uint32_t> cell_start_, cell_particles_;
};

}  // namespace spinshear::engine
