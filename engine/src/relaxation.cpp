#include "relaxation.hpp"

#include <algorithm>
#include <cmath>

#include "spinshear/engine/box.hpp"

namespace spinshear::engine {

std::uint64_t fire_relax(double length, Particles& p, const std::vector<double>& radii,
                         double tolerance, std::uint64_t limit, const NeighbourList& list,
                         const std::function<void()>& rebuild) {
  const std::size_t n = p.size();
  const LeesEdwardsBox box(length, 0.0, 1.0);
  std::vector<double> storage(4 * n, 0.0);  // one block: GCC 12 misreads four at -O3
  double* vx = storage.data();
  double* vy = vx + n;
  double* fx = vy + n;
  double* fy = fx + n;
  double dt = 0.05, alpha = 0.1, drift = 0.0;
  std::uint64_t since_negative = 0;
  for (std::uint64_t iteration = 0; iteration < limit; ++iteration) {
    std::fill(fx, fx + 2 * n, 0.0);
    bool overlapping = false;
    for (std::size_t k = 0; k < list.pair_count(); ++k) {
      const std::uint32_t i = list.first()[k], j = list.second()[k];
      const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], 0.0);
      const double r = std::sqrt(s.dx * s.dx + s.dy * s.dy);
      const double contact = radii[i] + radii[j];
      if (r >= contact) continue;
      overlapping = overlapping || contact - r > tolerance * contact;
      const double f = (contact - r) / std::max(r, 1e-12);
      fx[j] += f * s.dx;
      fy[j] += f * s.dy;
      fx[i] -= f * s.dx;
      fy[i] -= f * s.dy;
    }
    if (!overlapping) return iteration + 1;
    // FIRE: mix the velocity towards the force, reset when going uphill.
    double power = 0, v_norm = 0, f_norm = 0;
    for (std::size_t i = 0; i < n; ++i) {
      power += fx[i] * vx[i] + fy[i] * vy[i];
      v_norm += vx[i] * vx[i] + vy[i] * vy[i];
      f_norm += fx[i] * fx[i] + fy[i] * fy[i];
    }
    v_norm = std::sqrt(v_norm);
    f_norm = std::sqrt(f_norm);
    if (power > 0) {
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] = (1 - alpha) * vx[i] + alpha * v_norm * fx[i] / f_norm;
        vy[i] = (1 - alpha) * vy[i] + alpha * v_norm * fy[i] / f_norm;
      }
      if (++since_negative > 5) {
        dt = std::min(dt * 1.1, 0.5);
        alpha *= 0.99;
      }
    } else {
      std::fill(vx, vx + 2 * n, 0.0);
      dt *= 0.5;
      alpha = 0.1;
      since_negative = 0;
    }
    double largest = 0;
    for (std::size_t i = 0; i < n; ++i) {
      vx[i] += fx[i] * dt;
      vy[i] += fy[i] * dt;
      double mx = vx[i] * dt, my = vy[i] * dt;
      const double move = std::hypot(mx, my);
      if (move > 0.05) {  // no disk jumps further than 0.05 a per iteration
        mx *= 0.05 / move;
        my *= 0.05 / move;
      }
      largest = std::max(largest, std::min(move, 0.05));
      p.x[i] = wrap(p.x[i] + mx, length);
      p.y[i] = wrap(p.y[i] + my, length);
    }
    drift += largest;
    if (2.0 * drift >= list.skin()) {
      rebuild();
      drift = 0.0;
    }
  }
  return 0;
}

}  // namespace spinshear::engine
