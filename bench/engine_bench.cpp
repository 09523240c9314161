// Particle-steps per second of the engine, one thread (issue: engine benchmark).
// The reference scene ν = 0.7, μ = 0.3, γ̇ = 1e-3, τ̃ = 0, L = 200, Δt = 0.01; the same with
// each effect switched off in turn; and N from 1e3 to 1e5 at ν = 0.7.
#include <benchmark/benchmark.h>

#include <cmath>

#include "reference_scene.hpp"
#include "spinshear/engine/simulation.hpp"

namespace {
using spinshear::engine::Scene;
using spinshear::engine::Simulation;

using spinshear::bench::reference_scene;

void run_scene(benchmark::State& state, const Scene& scene, std::uint64_t warmup = 2000,
               unsigned threads = 1) {
  spinshear::engine::NumericalOptions options;
  options.threads = threads;
  Simulation sim(scene, options);
  sim.advance(warmup);  // leave the lattice start behind
  for (auto _ : state) sim.advance(100);
  const double particle_steps =
      static_cast<double>(state.iterations()) * 100.0 * static_cast<double>(sim.size());
  state.counters["N"] = static_cast<double>(sim.size());
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  state.counters["pairs_per_particle"] =
      static_cast<double>(sim.neighbour_list().pair_count()) / static_cast<double>(sim.size());
}

void BM_Reference(benchmark::State& state) {
  run_scene(state, reference_scene());
}
// After a strain of 1 the memory order of the particles no longer follows space: the cost
// of a well-mixed state, as in a long run.
void BM_ReferenceAfterStrain1(benchmark::State& state) {
  run_scene(state, reference_scene(), 100000);
}
void BM_NoFriction(benchmark::State& state) {
  Scene s = reference_scene();
  s.mu = 0.0;
  run_scene(state, s);
}
void BM_NoShear(benchmark::State& state) {
  Scene s = reference_scene();
  s.gamma_dot = 0.0;
  s.velocity_noise = 1e-3;
  run_scene(state, s);
}
void BM_WithTorque(benchmark::State& state) {
  Scene s = reference_scene();
  s.tau = 1e-6;
  run_scene(state, s);
}
void BM_SignFriction(benchmark::State& state) {
  Scene s = reference_scene();
  s.friction = spinshear::engine::FrictionRule::sign;
  run_scene(state, s);
}
// Collision tracking with a sink that only counts: the engine's share of recording.
struct CountingSink : spinshear::engine::CollisionSink {
  std::uint64_t collisions = 0;
  void on_collision(const spinshear::engine::CollisionRecord&) override { ++collisions; }
};
void BM_TrackingCollisions(benchmark::State& state) {
  Simulation sim(reference_scene());
  sim.advance(2000);
  CountingSink sink;
  sim.start_tracking(&sink);
  for (auto _ : state) sim.advance(100);
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 100.0 * static_cast<double>(sim.size()),
      benchmark::Counter::kIsRate);
  state.counters["collisions_per_step"] =
      static_cast<double>(sink.collisions) / (static_cast<double>(state.iterations()) * 100.0);
}
// Threads inside one run (OpenMP), bitwise the same results.
void BM_ReferenceThreads(benchmark::State& state) {
  run_scene(state, reference_scene(), 2000, static_cast<unsigned>(state.range(0)));
  state.counters["threads"] = static_cast<double>(state.range(0));
}
void BM_Size(benchmark::State& state) {
  Scene s = reference_scene();
  s.box = std::sqrt(static_cast<double>(state.range(0)) * M_PI / s.nu);
  run_scene(state, s);
}
}  // namespace

BENCHMARK(BM_Reference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferenceAfterStrain1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NoFriction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NoShear)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WithTorque)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SignFriction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackingCollisions)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferenceThreads)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Size)->Arg(1000)->Arg(3000)->Arg(10000)->Arg(30000)->Arg(100000)->Unit(
    benchmark::kMillisecond);
BENCHMARK_MAIN();
