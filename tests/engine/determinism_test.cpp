// Same scene and seed: bitwise-identical trajectories and summaries, also after a restore.
#include <gtest/gtest.h>

#include <cstring>

#include "spinshear/engine/protocol.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

using test_support::same_bits;

Scene scene() {
  return {.nu = 0.7, .mu = 0.3, .gamma_dot = 5e-3, .tau = 1e-5, .box = 16.0, .seed = 42};
}

bool same_state(const Particles& a, const Particles& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.vx, b.vx) &&
         same_bits(a.vy, b.vy) && same_bits(a.omega, b.omega) && same_bits(a.fx, b.fx) &&
         same_bits(a.torque, b.torque);
}

Summary run_once() {
  Simulation sim(scene());
  Measurement m(sim);
  RunProtocol protocol;
  protocol.warmup_steps = 2000;
  protocol.measure_steps = 6000;
  protocol.sample_interval = 10;
  run_protocol(sim, m, protocol);
  return m.summary();
}

TEST(Determinism, TwoRunsGiveBitwiseIdenticalSummaries) {
  const Summary a = run_once(), b = run_once();
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    EXPECT_EQ(std::memcmp(&a.observables[k].mean, &b.observables[k].mean, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.observables[k].standard_error, &b.observables[k].standard_error,
                          sizeof(double)),
              0);
  }
  EXPECT_TRUE(same_bits(a.gr_g, b.gr_g));
  EXPECT_EQ(a.g0.mean, b.g0.mean);
}

TEST(Determinism, RestoredStateContinuesBitForBit) {
  Simulation original(scene());
  original.advance(3000);
  const EngineState saved = original.save_state();
  original.advance(3000);

  Simulation restored(scene());
  restored.restore_state(saved);
  restored.advance(3000);
  EXPECT_EQ(restored.step_count(), original.step_count());
  EXPECT_TRUE(same_state(original.particles(), restored.particles()));
}

TEST(Determinism, RestoreRejectsAnotherScene) {
  Simulation a(scene());
  Scene other = scene();
  other.box = 20.0;
  Simulation b(other);
  EXPECT_THROW(b.restore_state(a.save_state()), std::invalid_argument);
}

}  // namespace
}  // namespace spinshear::engine
