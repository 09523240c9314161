#pragma once
// Initial states of physics.md §3: non-overlapping disks at any valid ν, the linear shear
// profile plus small noise, and ω = −γ̇/2.
#include <cstdint>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine {

struct PlacementReport {
  std::uint64_t sweeps = 0;         ///< hard-disk Monte Carlo sweeps used
  double lattice_min_distance = 0;  ///< nearest distance of the starting lattice
  double min_distance = 0;          ///< nearest pair distance of the final placement
};

/// Places N disks without overlap: the densest hexagon-like lattice that fits the box with
/// random vacancies, then hard-disk Monte Carlo that melts it and, where the lattice is too
/// tight, grows the radius to a (a Lubachevsky–Stillinger-like compression).
/// Throws SceneError when no placement is found.
PlacementReport place_disks(const Scene& scene, Particles& particles);

/// c = γ̇ (y − L/2) x̂ + noise with zero mean peculiar momentum, ω = −γ̇/2.
void assign_velocities(const Scene& scene, Particles& particles);

}  // namespace spinshear::engine
