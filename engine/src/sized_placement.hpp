#pragma once
// Placement of disks of several sizes (sized_placement.cpp).
#include "spinshear/engine/initial_state.hpp"

namespace spinshear::engine {

/// Places the scene's N disks of its size distribution without overlap; sets their radii.
/// Throws SceneError when no placement is found.
PlacementReport place_sized_disks(const Scene& scene, Particles& particles);

}  // namespace spinshear::engine
