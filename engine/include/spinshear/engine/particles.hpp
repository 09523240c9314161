#pragma once
// Particle state as a structure of arrays: one contiguous array per field, and the one list of
// those fields that every copy, permutation and checkpoint of the state walks.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace spinshear::engine {

/// Reduced units: a = m = κ = 1 (physics.md §1).
inline constexpr double kRadius = 1.0;
inline constexpr double kMass = 1.0;
inline constexpr double kStiffness = 1.0;
inline constexpr double kInertiaFactor = 0.5;  // K: I = K m a²
inline constexpr double kInertia = kInertiaFactor * kMass * kRadius * kRadius;

/// A disk of radius r at the seed's areal density: m = m_a (r/a)², I = K m r² (physics.md §12).
constexpr double disk_mass(double radius) {
  return kMass * (radius / kRadius) * (radius / kRadius);
}
constexpr double disk_inertia(double radius) {
  return kInertiaFactor * disk_mass(radius) * radius * radius;
}

struct Particles {
  std::vector<double> x, y;    ///< positions in [0, L)
  std::vector<double> vx, vy;  ///< velocities c (lab frame, streaming included)
  std::vector<double> omega;   ///< angular velocity about ẑ, counter-clockwise positive
  std::vector<double> fx, fy;  ///< contact forces of the last evaluation
  std::vector<double> torque;  ///< contact torques of the last evaluation (friction only)
  /// Radius of each disk [a]. Empty: every disk has the seed's radius a (a monodisperse scene
  /// keeps no array of ones and its kernels never read one).
  std::vector<double> radius;

  /// Every per-particle field, in this order: the state, then the radius.
  static constexpr std::array<std::vector<double> Particles::*, 9> kFields = {
      &Particles::x,  &Particles::y,  &Particles::vx,     &Particles::vy,    &Particles::omega,
      &Particles::fx, &Particles::fy, &Particles::torque, &Particles::radius};

  std::size_t size() const { return x.size(); }
  /// True when every disk has radius a (the seed's monodisperse scene).
  bool monodisperse() const { return radius.empty(); }
  double radius_of(std::size_t i) const { return radius.empty() ? kRadius : radius[i]; }
  double mass_of(std::size_t i) const { return radius.empty() ? kMass : disk_mass(radius[i]); }
  double inertia_of(std::size_t i) const {
    return radius.empty() ? kInertia : disk_inertia(radius[i]);
  }
  /// The largest radius [a].
  double max_radius() const {
    double largest = kRadius;
    if (!radius.empty()) {
      largest = radius[0];
      for (double r : radius) largest = r > largest ? r : largest;
    }
    return largest;
  }

  /// n disks at rest at the origin; the radii are kept (they must be n or none).
  void resize(std::size_t n) {
    for (auto field : kFields)
      if (field != &Particles::radius) (this->*field).assign(n, 0.0);
  }
  /// Calls f(field) for every field that holds values (the radius only when there is one).
  template <class F>
  void for_each_field(F&& f) {
    for (auto field : kFields)
      if (field != &Particles::radius || !radius.empty()) f(this->*field);
  }
  template <class F>
  void for_each_field(F&& f) const {
    for (auto field : kFields)
      if (field != &Particles::radius || !radius.empty()) f(this->*field);
  }
  /// Bytes held by the arrays.
  std::size_t memory_bytes() const {
    std::size_t bytes = 0;
    for (auto field : kFields) bytes += (this->*field).capacity() * sizeof(double);
    return bytes;
  }
};

/// `to` becomes `from` with `to.field[map[k]] = from.field[k]` (scatter) for every field.
inline void scatter(const Particles& from, const std::vector<std::uint32_t>& map, Particles& to) {
  const std::size_t n = from.size();
  for (auto field : Particles::kFields) {
    const std::vector<double>& source = from.*field;
    std::vector<double>& target = to.*field;
    if (source.empty()) {
      target.clear();
      continue;
    }
    target.resize(n);
    for (std::size_t k = 0; k < n; ++k) target[map[k]] = source[k];
  }
}

/// `to.field[k] = from.field[map[k]]` (gather) for every field.
inline void gather(const Particles& from, const std::vector<std::uint32_t>& map, Particles& to) {
  const std::size_t n = map.size();
  for (auto field : Particles::kFields) {
    const std::vector<double>& source = from.*field;
    std::vector<double>& target = to.*field;
    if (source.empty()) {
      target.clear();
      continue;
    }
    target.resize(n);
    for (std::size_t k = 0; k < n; ++k) target[k] = source[map[k]];
  }
}

}  // namespace spinshear::engine
