// Particle-steps per second of the engine, one thread (issue: engine benchmark).
// The reference scene ν = 0.7, μ = 0.3, γ̇ = 1e-3, τ̃ = 0, L = 200, Δt = 0.01; the same with
// each effect switched off in turn, and with each contact law and disk sizes of physics.md §12; N
// from 1e3 to 1e6 at ν = 0.7 on 1 and 2 threads, with the engine's memory per particle; and the
// cost of a mixed state with and without cell order.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "reference_scene.hpp"
#include "spinshear/engine/bond_order.hpp"
#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"

namespace {
using spinshear::engine::Scene;
using spinshear::engine::Simulation;

using spinshear::bench::reference_scene;

void run_scene(benchmark::State& state, const Scene& scene, std::uint64_t warmup = 2000,
               unsigned threads = 1, bool cell_order = true) {
  spinshear::engine::NumericalOptions options;
  options.threads = threads;
  options.cell_order = cell_order;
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
  state.counters["bytes_per_particle"] =
      static_cast<double>(sim.memory_bytes()) / static_cast<double>(sim.size());
}

void BM_Reference(benchmark::State& state) {
  run_scene(state, reference_scene());
}
// After a strain of 1 the ids of the particles no longer follow space: the cost of a
// well-mixed state, as in a long run, kept in cell order (1) or stored by id (0).
void BM_ReferenceAfterStrain1(benchmark::State& state) {
  run_scene(state, reference_scene(), 100000, 1, state.range(0) != 0);
  state.counters["cell_order"] = static_cast<double>(state.range(0));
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
// The contact laws and sizes of physics.md §12, each on the reference scene: what a law or
// per-particle sizes cost per particle-step (the seed's kernel pays for none of them).
void BM_NormalDamping(benchmark::State& state) {
  Scene s = reference_scene();
  s.restitution = 0.8;
  run_scene(state, s);
}
void BM_Hertz(benchmark::State& state) {
  Scene s = reference_scene();
  s.normal = "hertz";
  run_scene(state, s);
}
void BM_HertzDamped(benchmark::State& state) {
  Scene s = reference_scene();
  s.normal = "hertz";
  s.restitution = 0.8;
  run_scene(state, s);
}
void BM_Spring(benchmark::State& state) {
  Scene s = reference_scene();
  s.tangential = "spring";
  run_scene(state, s);
}
// Bidisperse 1:1.4, half small, at the reference ν (N = 6022 in L = 200).
void BM_Bidisperse(benchmark::State& state) {
  Scene s = reference_scene();
  s.sizes = spinshear::engine::size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  run_scene(state, s);
}
void BM_BidisperseSpring(benchmark::State& state) {
  Scene s = reference_scene();
  s.sizes = spinshear::engine::size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  s.tangential = "spring";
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
// Threads inside one run (a std::thread team), bitwise the same results.
void BM_ReferenceThreads(benchmark::State& state) {
  run_scene(state, reference_scene(), 2000, static_cast<unsigned>(state.range(0)));
  state.counters["threads"] = static_cast<double>(state.range(0));
}
// N from 1e3 to 1e6 on 1 and 2 threads at ν = 0.1, 0.7, 0.8 (arguments N, threads, 100 ν),
// after a warm-up of 2e7 particle-steps (200 to 2000 steps).
void BM_Size(benchmark::State& state) {
  Scene s = reference_scene();
  const auto n = static_cast<double>(state.range(0));
  s.nu = static_cast<double>(state.range(2)) / 100.0;
  s.box = std::sqrt(n * M_PI / s.nu);
  const auto warmup = static_cast<std::uint64_t>(std::clamp(2e7 / n, 200.0, 2000.0));
  run_scene(state, s, warmup, static_cast<unsigned>(state.range(1)));
  state.counters["threads"] = static_cast<double>(state.range(1));
  state.counters["nu"] = s.nu;
}
// The parts of a sample at the reference scene, each after the 50 steps between samples of
// `simulate`'s defaults (untimed), so that the by-id copy of the particles and cold caches are
// in it as in a run: ψ6 (bond_order.cpp) and g(r) with its contact-value ladder.
template <class Part>
void run_sample_part(benchmark::State& state, Part part) {
  Simulation sim(reference_scene());
  sim.advance(2000);
  for (auto _ : state) {
    state.PauseTiming();
    sim.advance(50);
    state.ResumeTiming();
    part(sim);
  }
  state.counters["N"] = static_cast<double>(sim.size());
}
void BM_SampleBondOrder(benchmark::State& state) {
  run_sample_part(state, [](const Simulation& sim) {
    benchmark::DoNotOptimize(spinshear::engine::bond_order(sim));
  });
}
void BM_SamplePairDistribution(benchmark::State& state) {
  Simulation first(reference_scene());
  spinshear::engine::Measurement measurement(first, {});
  run_sample_part(state, [&](const Simulation& sim) { measurement.add_pair_distribution(sim); });
}
}  // namespace

BENCHMARK(BM_Reference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferenceAfterStrain1)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NoFriction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NoShear)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WithTorque)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SignFriction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NormalDamping)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Hertz)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HertzDamped)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Spring)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bidisperse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BidisperseSpring)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackingCollisions)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SampleBondOrder)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SamplePairDistribution)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReferenceThreads)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Size)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}, {70, 10, 80}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_MAIN();
