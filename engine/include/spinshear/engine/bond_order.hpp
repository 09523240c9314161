#pragma once
// Hexatic bond-orientational order of the disks (physics.md §6), to tell a crystallised or
// banded dense state from a fluid one: ψ6(α) = Σ_β exp(6 i θ_αβ) / max(n_α, 6) over the n_α
// neighbours β of α closer than a cutoff, θ_αβ the bond angle. Dividing by at least six keeps a
// disk with one or two neighbours (dilute states) from counting as perfectly ordered.
#include <cstdint>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/contact_sums.hpp"
#include "spinshear/engine/particles.hpp"

namespace spinshear::engine {

class Simulation;

struct BondOrder {
  double local = 0;   ///< mean over the disks of |ψ6(α)| (0 for a disk alone)
  double global = 0;  ///< |mean over the disks of ψ6(α)|: one orientation over the box
  double crystalline_fraction = 0;  ///< fraction of disks with |ψ6(α)| > kCrystallineOrder
};

/// Neighbours are the disks closer than this (centre distance, in a): between the first and
/// second shells of a dense hexagonal packing (2.06a and 3.57a at ν = 0.85).
inline constexpr double kBondCutoff = 2.8;
/// |ψ6| above this counts a disk as crystalline.
inline constexpr double kCrystallineOrder = 0.7;

BondOrder bond_order(const Simulation& simulation);
/// The same of a state: its disks by id (their positions and radii), the box at `offset`. It
/// uses the calling thread's list of bonds (bond_pairs.hpp), so another thread may compute it
/// while the simulation steps on.
BondOrder bond_order(const Particles& by_id, const LeesEdwardsBox& box, double offset,
                     VectorPath path);

}  // namespace spinshear::engine
