#pragma once
// The reference scene of the benchmarks: ν = 0.7, μ = 0.3, γ̇ = 1e-3, τ̃ = 0, L = 200
// (N = 8913), Δt = 0.01.
#include "spinshear/engine/scene.hpp"

namespace spinshear::bench {

inline engine::Scene reference_scene(std::uint64_t seed = 7) {
  engine::Scene s;
  s.nu = 0.7;
  s.mu = 0.3;
  s.gamma_dot = 1e-3;
  s.tau = 0.0;
  s.box = 200.0;
  s.dt = 0.01;
  s.seed = seed;
  return s;
}

}  // namespace spinshear::bench
