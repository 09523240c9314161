#pragma once
// O(N²) reference for the contact laws of physics.md §2 and §12, written independently of the
// engine's kernel: every pair, minimum image by explicit images, no neighbour list, each law
// from its formula (Hooke with and without its dashpot, Hertz with Tsuji's, capped and sign
// Coulomb, the spring from the memory the engine holds), disks of any sizes.
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "spinshear/engine/laws/hertz.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::test_support {

struct BruteForces {
  std::vector<double> fx, fy, torque;
};

/// The spring's shear displacement s of each contact by (lower id, higher id), as the engine
/// holds it (the slip of the first listed disk on the second) turned to the lower id first
/// (empty for a law without memory).
inline std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<double, double>> spring_memory(
    const engine::Simulation& sim) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<double, double>> memory;
  const engine::ContactHistory& history = sim.contact_history();
  if (!history.active()) return memory;
  const auto& list = sim.neighbour_list();
  const auto& id = sim.storage_ids();
  for (std::uint32_t p : history.touching()) {
    const std::uint32_t a = id[list.first()[p]], b = id[list.second()[p]];
    const double* s = history.values() + p * history.width();
    const double sign = a < b ? 1.0 : -1.0;
    memory[std::minmax(a, b)] = {sign * s[0], sign * s[1]};
  }
  return memory;
}

inline BruteForces brute_force(const engine::Simulation& sim) {
  const auto& p = sim.particles();
  const auto& scene = sim.scene();
  const auto memory = spring_memory(sim);
  const double L = sim.box().length(), delta = sim.offset(), u = sim.box().image_velocity();
  const std::size_t n = p.size();
  BruteForces out{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
  const bool hertz = scene.normal == "hertz", spring = scene.tangential == "spring";
  const double log_e = std::log(scene.restitution);
  const double zeta = -log_e / std::sqrt(M_PI * M_PI + log_e * log_e);
  const double alpha = hertz ? engine::hertz_damping_coefficient(scene.restitution) : 0.0;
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
      const double ri = p.radius_of(i), rj = p.radius_of(j);
      const double r = std::sqrt(best);
      if (r >= ri + rj) continue;
      const double mi = ri * ri, mj = rj * rj;  // m ∝ r², a = m = 1
      const double m_eff = mi * mj / (mi + mj), r_eff = ri * rj / (ri + rj);
      const double kx = bdx / r, ky = bdy / r, tx = -ky, ty = kx;
      const double l = ri + rj - r;
      // ξ = (c_i − c_j) + (r_i ω_i + r_j ω_j) t with c_j of the image
      const double spin = ri * p.omega[i] + rj * p.omega[j];
      const double xix = p.vx[i] - (p.vx[j] + bdv) + spin * tx;
      const double xiy = p.vy[i] - p.vy[j] + spin * ty;
      const double xi_n = xix * kx + xiy * ky, xi_t = xix * tx + xiy * ty;
      double normal, stiffness_scale = 1.0;
      if (hertz) {
        const double contact_radius = std::sqrt(r_eff * l);
        stiffness_scale = contact_radius;
        normal = contact_radius * l + alpha * std::sqrt(m_eff * contact_radius) * xi_n;
      } else {
        normal = l + 2.0 * zeta * std::sqrt(m_eff) * xi_n;
      }
      const double load = std::max(normal, 0.0);
      double f = 0.0;
      if (scene.mu > 0 && spring) {
        const auto found =
            memory.find({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
        const double sx = found == memory.end() ? 0.0 : found->second.first;
        const double sy = found == memory.end() ? 0.0 : found->second.second;
        const double kt = scene.tangential_stiffness * stiffness_scale;
        f = kt * (sx * tx + sy * ty);
        const double magnitude = kt * std::hypot(sx, sy);
        if (magnitude > scene.mu * load) f *= scene.mu * load / magnitude;
      } else if (scene.mu > 0) {
        const double sign = (xi_t > 0) - (xi_t < 0);
        const double m_star = m_eff / 3.0;  // m_ij / (1 + 1/K)
        f = scene.friction == engine::FrictionRule::capped
                ? sign * std::min(scene.mu * load, m_star * std::abs(xi_t) / scene.dt)
                : sign * scene.mu * load;
      }
      out.fx[j] += normal * kx + f * tx;
      out.fy[j] += normal * ky + f * ty;
      out.fx[i] -= normal * kx + f * tx;
      out.fy[i] -= normal * ky + f * ty;
      out.torque[i] -= ri * f;
      out.torque[j] -= rj * f;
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
