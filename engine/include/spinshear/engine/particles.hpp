#pragma once
// Particle state as a structure of arrays: one contiguous array per field.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace spinshear::engine {

struct Particles {
  std::vector<double> x, y;    ///< positions in [0, L)
  std::vector<double> vx, vy;  ///< velocities c (lab frame, streaming included)
  std::vector<double> omega;   ///< angular velocity about ẑ, counter-clockwise positive
  std::vector<double> fx, fy;  ///< contact forces of the last evaluation
  std::vector<double> torque;  ///< contact torques of the last evaluation (friction only)

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    for (auto* field : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque}) field->assign(n, 0.0);
  }
};

}  // namespace spinshear::engine
