#pragma once
// The Lees–Edwards box of physics.md §3: periodic in x, the image above displaced by +Δ(t)
// and moving with +γ̇L. Δ derives from the integer step so that it never drifts.
#include <cmath>
#include <cstdint>

namespace spinshear::engine {

struct Separation {
  double dx, dy;  ///< r_j − r_i under the minimum image
  double dvx;     ///< correction to add to (c_j − c_i)_x: 0 or ±γ̇L
};

class LeesEdwardsBox {
 public:
  LeesEdwardsBox() = default;
  LeesEdwardsBox(double length, double gamma_dot, double dt)
      : length_(length), inverse_length_(1.0 / length), gamma_dot_(gamma_dot), dt_(dt) {}

  double length() const { return length_; }
  double area() const { return length_ * length_; }
  double gamma_dot() const { return gamma_dot_; }
  double dt() const { return dt_; }
  /// x-velocity of the upper image relative to the box: γ̇L.
  double image_velocity() const { return gamma_dot_ * length_; }
  /// Accumulated strain γ̇ t at an integer step.
  double strain(std::uint64_t step) const {
    return static_cast<double>(static_cast<long double>(step) * (long double)gamma_dot_ * dt_);
  }
  double time(std::uint64_t step) const {
    return static_cast<double>(static_cast<long double>(step) * (long double)dt_);
  }
  /// Δ(step) = (γ̇ L t) mod L, computed as L·frac(step·γ̇Δt) in extended precision from the
  /// integer step, so it stays exact to rounding over 1e9 steps and more.
  double offset(std::uint64_t step) const {
    const long double strain = static_cast<long double>(step) * (long double)gamma_dot_ * dt_;
    const long double fraction = strain - std::floor(strain);
    double delta = static_cast<double>(fraction * length_);
    return delta >= length_ ? 0.0 : delta;
  }

  /// Minimum image of r_j − r_i for the offset `delta` (physics.md §3): the one minimum-image
  /// code of the engine. `Sheared = false` is the plain periodic box (γ̇ = 0): no x shift and
  /// no image velocity, so the force loop of an unsheared scene does no shear arithmetic.
  template <bool Sheared = true>
  Separation image(double dx, double dy, double delta) const {
    double dvx = 0.0;
    const double half = 0.5 * length_;
    if (dy > half) {
      dy -= length_;
      if constexpr (Sheared) {
        dx -= delta;
        dvx = -image_velocity();
      }
    } else if (dy < -half) {
      dy += length_;
      if constexpr (Sheared) {
        dx += delta;
        dvx = image_velocity();
      }
    }
    dx -= length_ * std::rint(dx * inverse_length_);
    return {dx, dy, dvx};
  }
  Separation minimum_image(double dx, double dy, double delta) const {
    return image<true>(dx, dy, delta);
  }

  /// A coordinate moved back into [0, L): one period in the common case, exactly otherwise.
  double wrap(double v) const {
    if (v >= length_)
      v -= length_;
    else if (v < 0.0)
      v += length_;
    if (v >= length_ || v < 0.0) {  // far outside (only after the −Δ shift): wrap exactly
      v -= length_ * std::floor(v / length_);
      if (v >= length_) v = 0.0;
    }
    return v;
  }

 private:
  double length_ = 0.0;
  double inverse_length_ = 0.0;
  double gamma_dot_ = 0.0;
  double dt_ = 0.0;
};

}  // namespace spinshear::engine
