#pragma once
// Initial states of physics.md §3: non-overlapping disks at any valid ν, the linear shear
// profile plus small noise, and ω = −γ̇/2.
#include <cstdint>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine {

struct PlacementReport {
  std::uint64_t inflation_iterations =
      0;                                 ///< FIRE iterations of the soft inflation (0: none needed)
  std::uint64_t monte_carlo_sweeps = 0;  ///< hard-disk Monte Carlo sweeps
  double lattice_min_distance = 0;       ///< nearest distance of the starting lattice
  double min_distance = 0;               ///< nearest pair distance of the final placement
};

/// Places N disks without overlap: the widest-spaced hexagon-like lattice that fits the box,
/// with random vacancies; where it is too tight for radius a, a soft inflation (FIRE) at
/// 1.003 a opens it; then hard-disk Monte Carlo at radius a melts it. Disks of several sizes
/// (the scene's size distribution) get their radii and are placed by sized_placement.cpp.
/// Throws SceneError when no placement is found.
PlacementReport place_disks(const Scene& scene, Particles& particles);

/// c = γ̇ (y − L/2) x̂ + noise with zero mean peculiar momentum (mass-weighted for disks of
/// several sizes), ω = −γ̇/2.
void assign_velocities(const Scene& scene, Particles& particles);

}  // namespace spinshear::engine
