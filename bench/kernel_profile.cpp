// The hot loop alone, for callgrind and perf: the reference scene (or N disks at ν = 0.7),
// a warm-up, then `steps` plain steps between callgrind's instrumentation marks.
//   valgrind --tool=callgrind --collect-atstart=no build/release/bench/kernel_profile N threads
//   steps
// Without valgrind the marks do nothing and the program prints the wall-clock rate.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <vector>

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
  const bool cell_order = argc > 5 ? std::atoi(argv[5]) != 0 : true;
  // 1: the ids are shuffled after the warm-up, as by a long run that mixed the particles.
  const bool shuffle = argc > 6 && std::atoi(argv[6]) != 0;
  spinshear::engine::Scene scene = spinshear::bench::reference_scene();
  if (particles > 0) scene.box = std::sqrt(particles * M_PI / scene.nu);
  spinshear::engine::NumericalOptions options;
  options.threads = threads;
  options.cell_order = cell_order;
  spinshear::engine::Simulation sim(scene, options);
  sim.advance(warmup);
  if (shuffle) {
    const spinshear::engine::Particles p = sim.particles();
    std::vector<std::uint32_t> order(p.size());
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), std::mt19937(1));
    spinshear::engine::Particles q = p;
    for (auto field : {&spinshear::engine::Particles::x, &spinshear::engine::Particles::y,
                       &spinshear::engine::Particles::vx, &spinshear::engine::Particles::vy,
                       &spinshear::engine::Particles::omega})
      for (std::size_t k = 0; k < order.size(); ++k) (q.*field)[k] = (p.*field)[order[k]];
    sim.set_particles(q);
  }
  const auto start = std::chrono::steady_clock::now();
  CALLGRIND_START_INSTRUMENTATION;
  sim.advance(steps);
  CALLGRIND_STOP_INSTRUMENTATION;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double particle_steps = static_cast<double>(steps) * static_cast<double>(sim.size());
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto n = static_cast<double>(sim.size());
  std::printf(
      "N %zu threads %u cell order %d shuffled %d steps %llu: %.4g particle-steps/s, %zu list "
      "builds, engine %.0f B/particle, peak RSS %.0f B/particle\n",
      sim.size(), threads, cell_order ? 1 : 0, shuffle ? 1 : 0,
      static_cast<unsigned long long>(steps), particle_steps / seconds,
      static_cast<std::size_t>(sim.neighbour_list().builds()),
      static_cast<double>(sim.memory_bytes()) / n,
      1024.0 * static_cast<double>(usage.ru_maxrss) / n);
  return 0;
}
