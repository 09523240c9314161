#include "spinshear/engine/laws/hertz.hpp"

#include <cmath>
#include <map>
#include <mutex>

namespace spinshear::engine {

// RK4 through one head-on collision, x'' = −x^{3/2} − α x^{1/4} x' from x = 0, x' = 1, in
// steps of 1e-6 over the first 0.01 (where x^{1/4} has no bounded derivative) and of 2.5e-4
// after; the rebound speed is interpolated at x = 0. Accurate to about 1e-6 in e.
double hertz_restitution(double alpha) {
  auto acceleration = [alpha](double x, double v) {
    if (!(x > 0.0)) return 0.0;
    const double root = std::sqrt(x);
    return -x * root - alpha * std::sqrt(root) * v;
  };
  double x = 0.0, v = 1.0, t = 0.0;
  while (t < 200.0) {
    const double h = t < 0.01 ? 1e-6 : 2.5e-4;
    const double k1x = v, k1v = acceleration(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acceleration(x + 0.5 * h * k1x, k2x);
    const double k3x = v + 0.5 * h * k2v, k3v = acceleration(x + 0.5 * h * k2x, k3x);
    const double k4x = v + h * k3v, k4v = acceleration(x + h * k3x, k4x);
    const double next_x = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    const double next_v = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    t += h;
    if (!(next_x > 0.0)) {
      const double fraction = x / (x - next_x);
      return -(v + fraction * (next_v - v));
    }
    x = next_x;
    v = next_v;
  }
  return 0.0;  // the dashpot stopped the disks: no rebound
}

// e(α) falls from 1 at α = 0 to 0 (no rebound) near α = 2.3: bisection to 4·2⁻⁴⁸ in α. The
// last few answers are kept, since every kernel selection of a run asks again.
double hertz_damping_coefficient(double restitution) {
  if (restitution >= 1.0) return 0.0;
  static std::mutex mutex;
  static std::map<double, double> known;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = known.find(restitution); it != known.end()) return it->second;
  }
  double low = 0.0, high = 4.0;
  for (int iteration = 0; iteration < 48; ++iteration) {
    const double alpha = 0.5 * (low + high);
    (hertz_restitution(alpha) > restitution ? low : high) = alpha;
  }
  const double alpha = 0.5 * (low + high);
  const std::lock_guard<std::mutex> lock(mutex);
  if (known.size() > 64) known.clear();
  known.emplace(restitution, alpha);
  return alpha;
}

}  // namespace spinshear::engine
