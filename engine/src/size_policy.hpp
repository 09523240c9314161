#pragma once
// Disk sizes as a compile-time policy of the kernels (physics.md §12): the seed's disks, all
// of radius a and mass m, whose sizes are constants the compiler folds away (a monodisperse
// scene reads no radius and pays nothing), or disks of their own radii, read per pair.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "spinshear/engine/contact_law.hpp"
#include "spinshear/engine/particles.hpp"

namespace spinshear::engine::sizes {

/// The per-particle factors of the kicks, in storage order: Δt/(2 m_i) and Δt/(2 I_i).
struct KickFactors {
  std::vector<double> linear, angular;
  void update(const Particles& p, double half_dt) {
    const std::size_t n = p.radius.size();
    linear.resize(n);
    angular.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      linear[i] = half_dt / disk_mass(p.radius[i]);
      angular[i] = half_dt / disk_inertia(p.radius[i]);
    }
  }
};

/// What the kernels read of the sizes.
struct View {
  const double* __restrict radius = nullptr;
  const double* __restrict kick_linear = nullptr;
  const double* __restrict kick_angular = nullptr;
};

struct Seed {
  static constexpr bool sized = false;
  using Pair = SeedPair;
  static SeedPair pair(const View&, std::uint32_t, std::uint32_t) { return {}; }
  static constexpr double radius(const View&, std::uint32_t) { return kRadius; }
};

struct Disks {
  static constexpr bool sized = true;
  using Pair = SizedPair;
  static SizedPair pair(const View& v, std::uint32_t i, std::uint32_t j) {
    return SizedPair::of(v.radius[i], v.radius[j]);
  }
  static double radius(const View& v, std::uint32_t i) { return v.radius[i]; }
};

}  // namespace spinshear::engine::sizes
