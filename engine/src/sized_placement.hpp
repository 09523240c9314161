#pragma once
// Placement of disks of several sizes (sized_placement.cpp).
#include "spinshear/engine/initial_state.hpp"

namespace spinshear::engine {

/// The skin of the placement's own neighbour list [a]: larger than a run's (0.3 a), so that the
/// relaxation's moves stay inside it; validate() asks for a box of three of its cells.
inline constexpr double kPlacementSkin = 0.5;
/// The placement relaxes the disks at radii up to this factor of their own, so that none
/// overlaps at its own radius afterwards.
inline constexpr double kInflation = 1.003;

/// Places the scene's N disks of its size distribution without overlap; sets their radii.
/// Throws SceneError when no placement is found.
PlacementReport place_sized_disks(const Scene& scene, Particles& particles);

}  // namespace spinshear::engine
