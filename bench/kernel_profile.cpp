// The hot loop alone, for callgrind and perf: the reference scene (or N disks at ν = 0.7),
// a warm-up, then `steps` plain steps between callgrind's instrumentation marks.
//   valgrind --tool=callgrind --collect-atstart=no build/release/bench/kernel_profile N threads
//   steps
// Without valgrind the marks do nothing and the program prints the wall-clock rate.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

#include "reference_scene.hpp"
#include "spinshear/engine/simulation.hpp"

int main(int argc, char** argv) {
  const double particles = argc > 1 ? std::atof(argv[1]) : 0.0;
  const unsigned threads = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1;
  const auto steps = argc > 3 ? static_cast<std::uint64_t>(std::atoll(argv[3])) : 200;
  const auto warmup = argc > 4 ? static_cast<std::uint64_t>(std::atoll(argv[4])) : 500;
  spinshear::engine::Scene scene = spinshear::bench::reference_scene();
  if (particles > 0) scene.box = std::sqrt(particles * M_PI / scene.nu);
  spinshear::engine::NumericalOptions options;
  options.threads = threads;
  spinshear::engine::Simulation sim(scene, options);
  sim.advance(warmup);
  const auto start = std::chrono::steady_clock::now();
  CALLGRIND_START_INSTRUMENTATION;
  sim.advance(steps);
  CALLGRIND_STOP_INSTRUMENTATION;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double particle_steps = static_cast<double>(steps) * static_cast<double>(sim.size());
  std::printf("N %zu threads %u steps %llu: %.4g particle-steps/s, %zu list builds\n", sim.size(),
              threads, static_cast<unsigned long long>(steps), particle_steps / seconds,
              static_cast<std::size_t>(sim.neighbour_list().builds()));
  return 0;
}
