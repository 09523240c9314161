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

/// The peculiar displacements P_i since the last build and the running max of |P_i|²: the
/// drift writes them (integrator.hpp), the rebuild test reads them.
struct PeculiarDisplacements {
  std::vector<double> x, y;
  double max_sq = 0.0;
};

/// The exact state of a list (checkpoints): its pairs, displacements and build counters.
struct NeighbourListState {
  std::vector<std::uint32_t> first, second;
  PeculiarDisplacements displacements;
  std::uint64_t build_step = 0, builds = 0;
};

class NeighbourList {
 public:
  NeighbourList() = default;
  /// Every pair closer than guard_radius + skin.
  NeighbourList(double guard_radius, double skin) : guard_radius_(guard_radius), skin_(skin) {}
  /// A contact list: every pair closer than r_i + r_j + skin, with the radii of the particles
  /// it is built from (a for all when they have none); the guard radius is 2 r_max.
  static NeighbourList for_contacts(double max_radius, double skin) {
    NeighbourList list(2.0 * max_radius, skin);
    list.per_pair_radius_ = true;
    return list;
  }

  /// All pairs (i < j) within the list radius at offset `delta`; resets displacements.
  void build(const Particles& particles, const LeesEdwardsBox& box, double delta,
             std::uint64_t step);

  /// The particles in the order of the list's cells (row by row, stable within a cell): the
  /// storage index each new position takes its particle from.
  std::vector<std::uint32_t> cell_order(const Particles& particles,
                                        const LeesEdwardsBox& box) const;

  /// True when a pair closer than the guard radius could be missing.
  bool needs_rebuild(const LeesEdwardsBox& box, std::uint64_t step) const {
    const double elapsed = box.dt() * static_cast<double>(step - build_step_);
    const double p = std::sqrt(displacements_.max_sq);
    return 2.0 * p + box.gamma_dot() * elapsed * (guard_radius_ + 4.0 * p) >= skin_;
  }

  double guard_radius() const { return guard_radius_; }
  double skin() const { return skin_; }
  double list_radius() const { return guard_radius_ + skin_; }
  std::size_t pair_count() const { return first_.size(); }
  /// The pairs (first < second, in storage indices), sorted by first.
  const std::vector<std::uint32_t>& first() const { return first_; }
  const std::vector<std::uint32_t>& second() const { return second_; }
  std::uint64_t build_step() const { return build_step_; }
  std::uint64_t builds() const { return builds_; }
  PeculiarDisplacements& displacements() { return displacements_; }
  const PeculiarDisplacements& displacements() const { return displacements_; }
  /// Bytes held by the list's arrays (pairs, displacements, cells).
  std::size_t memory_bytes() const {
    return (first_.capacity() + second_.capacity() + cell_start_.capacity() +
            cell_particles_.capacity()) *
               sizeof(std::uint32_t) +
           (displacements_.x.capacity() + displacements_.y.capacity()) * sizeof(double);
  }

  NeighbourListState state() const {
    return {first_, second_, displacements_, build_step_, builds_};
  }
  void restore(NeighbourListState state) {
    first_ = std::move(state.first);
    second_ = std::move(state.second);
    displacements_ = std::move(state.displacements);
    build_step_ = state.build_step;
    builds_ = state.builds;
  }

 private:
  std::size_t cells_per_side(double length) const;
  double guard_radius_ = 2.0;
  double skin_ = 0.3;
  bool per_pair_radius_ = false;
  std::vector<std::uint32_t> first_, second_;
  PeculiarDisplacements displacements_;
  std::uint64_t build_step_ = 0;
  std::uint64_t builds_ = 0;
  std::vector<std::uint32_t> cell_start_, cell_particles_;
};

}  // namespace spinshear::engine
