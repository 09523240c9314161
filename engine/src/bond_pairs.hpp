#pragma once
// The pairs a sample's structure (bond_order.cpp) walks: every pair of disks closer than a
// reach, from a list with a skin kept between samples. A sample used to find its bonds by a cell
// pass of its own, half of what its samples cost a run at the reference scene's defaults
// (docs/engine.md, "What a sample costs"); a dense flow moves its disks little in the 50 steps
// between samples, so the list holds for many of them.
//
// The list is checked against the positions alone, never against the engine's history: with
// u_k the displacement of disk k since the build (its minimum image at today's offset)
// and ε the strain since the build (the change of the offset Δ over L), a pair's separation
// changes as s = s_b + ũ_j − ũ_i + ε (s_b)_y x̂, with ũ = u − ε (y_b − L/2) x̂ the peculiar
// displacement (physics.md §3). So every pair now within the reach r was within
// (r + 2 max|ũ|) / (1 − |ε|) at the build, and the list holds while that is below its radius.
// Another simulation or another box moves the disks and rebuilds it.
//
// The pairs are kept in one order, (i, j) by particle id with i < j, whatever positions the list
// was built from, so the sums over the pairs within the reach are the same bit for bit whenever
// the list was built: a resumed run continues the same ψ6. (By id, not in the engine's storage
// order: that is re-sorted at every rebuild of the force's list, which would rebuild this one.)
#include <cstdint>
#include <vector>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/particles.hpp"

namespace spinshear::engine {

class BondPairs {
 public:
  /// A list of this skin [a], cut to a tenth of the box in a small one.
  explicit BondPairs(double skin) : skin_(skin) {}

  /// Makes the list hold every pair closer than `reach` at offset `delta` (reach ≤ L/3),
  /// rebuilding it only when the particles have moved too far since its build.
  void update(const Particles& p, const LeesEdwardsBox& box, double delta, double reach);

  /// Row i: the partners j > i of disk i, ascending, at `partner()[start()[i]]` to
  /// `partner()[start()[i + 1] − 1]`.
  const std::vector<std::uint32_t>& start() const { return start_; }
  const std::vector<std::uint32_t>& partner() const { return partner_; }
  /// The row of each entry of partner(): i of the pair (i, j).
  const std::vector<std::uint32_t>& first() const { return first_; }
  /// Builds so far (tests).
  std::uint64_t builds() const { return builds_; }

 private:
  bool holds(const Particles& p, const LeesEdwardsBox& box, double delta, double reach) const;
  void build(const Particles& p, const LeesEdwardsBox& box, double delta, double reach);

  double skin_, reach_ = 0, radius_ = 0, length_ = 0, delta_ = 0;
  std::vector<double> x_, y_;  ///< each disk's position at the build
  std::vector<std::uint32_t> start_, partner_, first_;
  std::vector<std::uint64_t> found_, by_second_;  ///< the build's pairs, (i, j) as i·2³² + j
  std::vector<std::uint32_t> count_;
  std::uint64_t builds_ = 0;
};

/// The list of ψ6's bonds of the calling thread, kept between its samples.
BondPairs& thread_bond_pairs();

}  // namespace spinshear::engine
