#pragma once
// O(N²) reference for the contact law of physics.md §2, written independently of the
// engine's kernel: every pair, minimum image by explicit images, no neighbour list.
#include <cmath>
#include <vector>

#include "spinshear/engine/simulation.hpp"

namespace spinshear::test_support {

struct BruteForces {
  std::vector<double> fx, fy, torque;
};

inline BruteForces brute_force(const engine::Simulation& sim) {
  const auto& p = sim.particles();
  const auto& scene = sim.scene();
  const double L = sim.box().length(), delta = sim.offset(), u = sim.box().image_velocity();
  const std::size_t n = p.size();
  BruteForces out{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
  const double m_star = 1.0 / (2.0 * (1.0 + 1.0 / 0.5));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      // Try every image of j (3 rows × 5 columns: the offset can push a row two boxes
      // over) and keep the nearest.
      double best = 1e300, bdx = 0, bdy = 0, bdv = 0;
      for (int sy = -1; sy <= 1; ++sy)
        for (int sx = -2; sx <= 2; ++sx) {
          const double dx = p.x[j] + sy * delta + sx * L - p.x[i];
          const double dy = p.y[j] + sy * L - p.y[i];
          if (dx * dx + dy * dy < best) {
            best = dx * dx + dy * dy;
            bdx = dx;
            bdy = dy;
            bdv = sy * u;
          }
        }
      const double r = std::sqrt(best);
      if (r >= 2.0) continue;
      const double kx = bdx / r, ky = bdy / r, tx = -ky, ty = kx;
      const double l = 2.0 - r;
      // ξ = (c_i − c_j) + a (ω_i + ω_j) t with c_j of the image
      const double xix = p.vx[i] - (p.vx[j] + bdv) + (p.omega[i] + p.omega[j]) * tx;
      const double xiy = p.vy[i] - p.vy[j] + (p.omega[i] + p.omega[j]) * ty;
      const double xi_t = xix * tx + xiy * ty;
      double f = 0.0;
      if (scene.mu > 0) {
        const double sign = (xi_t > 0) - (xi_t < 0);
        f = scene.friction == engine::FrictionRule::capped
                ? sign * std::min(scene.mu * l, m_star * std::abs(xi_t) / scene.dt)
                : sign * scene.mu * l;
      }
      out.fx[j] += l * kx + f * tx;
      out.fy[j] += l * ky + f * ty;
      out.fx[i] -= l * kx + f * tx;
      out.fy[i] -= l * ky + f * ty;
      out.torque[i] -= f;
      out.torque[j] -= f;
    }
  return out;
}

/// Pairs closer than `radius` by brute force, as (i, j) with i < j.
inline std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_pairs(
    const engine::Simulation& sim, double radius) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  const auto& p = sim.particles();
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const auto s = sim.box().minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], sim.offset());
      if (s.dx * s.dx + s.dy * s.dy < radius * radius) pairs.emplace_back(i, j);
    }
  return pairs;
}

}  // namespace spinshear::test_support
