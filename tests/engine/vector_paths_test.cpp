// Vector paths (docs/engine.md): the particle loops compiled for x86-64-v2, AVX2 and AVX-512
// give the same results bit for bit; each path this CPU has is forced in turn.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "spinshear/engine/simulation.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;
using test_support::same_bits;

struct Outcome {
  Particles particles;
  std::vector<ContactSums> sums;
  std::size_t records = 0;
};

Outcome run(VectorPath path, unsigned threads) {
  Scene s;
  s.nu = 0.72;
  s.box = 16.0;
  s.mu = 0.4;
  s.gamma_dot = 0.02;
  s.tau = 2e-4;
  s.restitution = 0.8;
  s.seed = 31;
  NumericalOptions options;
  options.vector = path;
  options.threads = threads;
  options.particles_per_thread = 1;  // the threaded path even in this small box
  Simulation sim(s, options);
  EXPECT_EQ(sim.vector_path(), path);
  Recorder recorder;
  Outcome out;
  sim.advance(300);
  sim.start_tracking(&recorder);
  for (int k = 0; k < 20; ++k) {
    sim.advance(30);
    out.sums.push_back(sim.advance_measured());
  }
  sim.stop_tracking();
  out.particles = sim.particles();
  out.records = recorder.records.size();
  return out;
}

TEST(VectorPaths, EveryPathThisCpuHasGivesTheBaselineBits) {
  const Outcome baseline = run(VectorPath::baseline, 1);
  std::size_t compared = 0;
  for (VectorPath path : {VectorPath::avx2, VectorPath::avx512}) {
    if (!vector_path_available(path)) continue;
    for (unsigned threads : {1u, 2u}) {
      const Outcome wide = run(path, threads);
      for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy,
                         &Particles::omega, &Particles::fx, &Particles::fy, &Particles::torque})
        EXPECT_TRUE(same_bits(baseline.particles.*field, wide.particles.*field))
            << vector_path_name(path) << " on " << threads << " threads";
      ASSERT_EQ(baseline.sums.size(), wide.sums.size());
      for (std::size_t k = 0; k < baseline.sums.size(); ++k)
        EXPECT_EQ(std::memcmp(&baseline.sums[k].stress_sum, &wide.sums[k].stress_sum,
                              sizeof(baseline.sums[k].stress_sum)),
                  0);
      EXPECT_EQ(baseline.records, wide.records);
      ++compared;
    }
  }
  EXPECT_GT(baseline.records, 0u);
  std::printf("compared %zu wide runs with the baseline path\n", compared);
}

TEST(VectorPaths, TheEnvironmentChoosesAndBadValuesAreNamed) {
  ASSERT_EQ(setenv("SPINSHEAR_VECTOR", "baseline", 1), 0);
  EXPECT_EQ(resolve_vector_path(VectorPath::automatic), VectorPath::baseline);
  ASSERT_EQ(setenv("SPINSHEAR_VECTOR", "sse9", 1), 0);
  try {
    resolve_vector_path(VectorPath::automatic);
    ADD_FAILURE() << "an unknown path was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SPINSHEAR_VECTOR=sse9"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("baseline, avx2 and avx512"), std::string::npos);
  }
  ASSERT_EQ(unsetenv("SPINSHEAR_VECTOR"), 0);
  const VectorPath widest = resolve_vector_path(VectorPath::automatic);
  EXPECT_TRUE(vector_path_available(widest));
  EXPECT_NE(widest, VectorPath::automatic);
}

}  // namespace
}  // namespace spinshear::engine
