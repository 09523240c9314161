// A checkpoint taken in the middle of the window, collisions open, restores bit for bit.
#include "spinshear/engine/checkpoint.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "spinshear/engine/protocol.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;

Scene scene() {
  return {.nu = 0.6, .mu = 0.4, .gamma_dot = 1e-2, .tau = 3e-5, .box = 16.0, .seed = 77};
}

RunProtocol protocol() {
  RunProtocol p;
  p.warmup_steps = 1000;
  p.measure_steps = 4000;
  p.sample_interval = 10;
  p.gr_interval = 5;
  return p;
}

bool same(const CollisionRecord& a, const CollisionRecord& b) {
  return a.i == b.i && a.j == b.j && a.first_step == b.first_step && a.last_step == b.last_step &&
         std::memcmp(&a.pre, &b.pre, sizeof a.pre) == 0 &&
         std::memcmp(&a.post, &b.post, sizeof a.post) == 0 && a.max_overlap == b.max_overlap &&
         a.interference == b.interference && a.complete == b.complete;
}

TEST(Checkpoint, RestoredMidWindowRunEqualsTheUninterruptedOne) {
  Recorder straight_records;
  Simulation straight(scene());
  Measurement straight_measurement(straight);
  RunHooks straight_hooks;
  straight_hooks.collisions = &straight_records;
  ASSERT_TRUE(run_protocol(straight, straight_measurement, protocol(), straight_hooks));
  ASSERT_GT(straight_records.records.size(), 50u);

  // Pause in the window, checkpoint, and continue in a fresh process-like object.
  Recorder first_records;
  std::vector<std::uint8_t> bytes;
  {
    Simulation sim(scene());
    Measurement measurement(sim);
    RunHooks hooks;
    hooks.collisions = &first_records;
    hooks.should_pause = [](std::uint64_t step) { return step == 2730; };
    ASSERT_FALSE(run_protocol(sim, measurement, protocol(), hooks));
    ASSERT_TRUE(sim.tracking());
    bytes = save_checkpoint(sim, measurement);
  }
  Recorder second_records;
  Simulation resumed(scene());
  Measurement resumed_measurement(resumed);
  restore_checkpoint(bytes, resumed, resumed_measurement, &second_records);
  EXPECT_EQ(resumed.step_count(), 2730u);
  RunHooks hooks;
  hooks.collisions = &second_records;
  ASSERT_TRUE(run_protocol(resumed, resumed_measurement, protocol(), hooks));

  std::vector<CollisionRecord> joined = first_records.records;
  joined.insert(joined.end(), second_records.records.begin(), second_records.records.end());
  ASSERT_EQ(joined.size(), straight_records.records.size());
  for (std::size_t k = 0; k < joined.size(); ++k)
    EXPECT_TRUE(same(joined[k], straight_records.records[k])) << k;
  const Summary a = straight_measurement.summary(), b = resumed_measurement.summary();
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    EXPECT_EQ(a.observables[k].mean, b.observables[k].mean) << name(static_cast<Observable>(k));
    EXPECT_EQ(a.observables[k].standard_error, b.observables[k].standard_error);
  }
  EXPECT_EQ(a.g0.mean, b.g0.mean);
  EXPECT_EQ(a.gr_g, b.gr_g);
}

TEST(Checkpoint, ForeignOrDamagedBytesAreRefusedAndChangeNothing) {
  Simulation sim(scene());
  Measurement measurement(sim);
  sim.advance(100);
  const auto bytes = save_checkpoint(sim, measurement);

  Simulation other(scene());
  Measurement other_measurement(other);
  const auto before = other.particles().x;
  std::vector<std::uint8_t> truncated(bytes.begin(),
                                      bytes.begin() + static_cast<long>(bytes.size() / 2));
  EXPECT_THROW(restore_checkpoint(truncated, other, other_measurement), CheckpointError);
  std::vector<std::uint8_t> garbage(64, 7);
  EXPECT_THROW(restore_checkpoint(garbage, other, other_measurement), CheckpointError);
  EXPECT_EQ(other.particles().x, before);
  EXPECT_EQ(other.step_count(), 0u);

  Scene changed = scene();
  changed.mu = 0.5;
  Simulation foreign(changed);
  Measurement foreign_measurement(foreign);
  try {
    restore_checkpoint(bytes, foreign, foreign_measurement);
    FAIL() << "a checkpoint of another scene must be refused";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("another scene"), std::string::npos);
  }
}

}  // namespace
}  // namespace spinshear::engine
