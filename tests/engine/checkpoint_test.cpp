// A checkpoint taken in the middle of the window, collisions open, restores bit for bit.
#include "spinshear/engine/checkpoint.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "spinshear/engine/protocol.hpp"
#include "support/engine_records.hpp"
#include "support/test_names.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;

Scene scene() {
  return {.nu = 0.6, .mu = 0.4, .gamma_dot = 1e-2, .tau = 3e-5, .box = 16.0, .seed = 77};
}

// Disks of two sizes, Hertz with its dashpot and the tangential spring: every part of the
// state a checkpoint holds (radii, contacts' memory, each open collision's books).
Scene spring_scene() {
  Scene s = scene();
  s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  s.box = 20.0;
  s.normal = "hertz";
  s.restitution = 0.8;
  s.tangential = "spring";
  return s;
}

RunProtocol protocol() {
  RunProtocol p;
  p.warmup_steps = 1000;
  p.measure_steps = 4000;
  p.sample_interval = 10;
  p.gr_interval = 5;
  return p;
}

// The protocol run in `sim` to its end, its collisions into `recorder`.
void run_to_end(Simulation& sim, Measurement& measurement, Recorder& recorder) {
  RunHooks hooks;
  hooks.collisions = &recorder;
  ASSERT_TRUE(run_protocol(sim, measurement, protocol(), hooks));
}

// A run of `s` paused at `step` (its collisions into `recorder`), checkpointed by
// `save(sim, measurement)`: save_checkpoint, or the writer of an earlier format.
template <class Save>
std::vector<std::uint8_t> paused_checkpoint(const Scene& s, Recorder& recorder, std::uint64_t step,
                                            Save&& save) {
  Simulation sim(s);
  Measurement measurement(sim);
  RunHooks hooks;
  hooks.collisions = &recorder;
  hooks.should_pause = [step](std::uint64_t now) { return now == step; };
  EXPECT_FALSE(run_protocol(sim, measurement, protocol(), hooks));
  return save(sim, measurement);
}

std::vector<std::uint8_t> paused_checkpoint(const Scene& s, Recorder& recorder,
                                            std::uint64_t step = 1500) {
  return paused_checkpoint(s, recorder, step, [](const Simulation& sim, const Measurement& m) {
    return save_checkpoint(sim, m);
  });
}

bool same(const CollisionRecord& a, const CollisionRecord& b) {
  return a.i == b.i && a.j == b.j && a.first_step == b.first_step && a.last_step == b.last_step &&
         std::memcmp(&a.pre, &b.pre, sizeof a.pre) == 0 &&
         std::memcmp(&a.post, &b.post, sizeof a.post) == 0 && a.max_overlap == b.max_overlap &&
         a.interference == b.interference && a.complete == b.complete &&
         std::memcmp(&a.friction_work, &b.friction_work, sizeof(double)) == 0 &&
         std::memcmp(&a.normal_work, &b.normal_work, sizeof(double)) == 0 &&
         std::memcmp(&a.spring_energy, &b.spring_energy, sizeof(double)) == 0;
}

class Checkpoint : public ::testing::TestWithParam<test_support::Named<Scene (*)()>> {};

TEST_P(Checkpoint, RestoredMidWindowRunEqualsTheUninterruptedOne) {
  const auto scene = GetParam().value;
  Recorder straight_records;
  Simulation straight(scene());
  Measurement straight_measurement(straight);
  run_to_end(straight, straight_measurement, straight_records);
  ASSERT_GT(straight_records.records.size(), 50u);

  // Pause in the window, checkpoint, and continue in a fresh process-like object.
  Recorder first_records;
  const std::vector<std::uint8_t> bytes = paused_checkpoint(
      scene(), first_records, 2730, [](const Simulation& sim, const Measurement& m) {
        EXPECT_TRUE(sim.tracking());
        return save_checkpoint(sim, m);
      });
  Recorder second_records;
  Simulation resumed(scene());
  Measurement resumed_measurement(resumed);
  restore_checkpoint(bytes, resumed, resumed_measurement, &second_records);
  EXPECT_EQ(resumed.step_count(), 2730u);
  run_to_end(resumed, resumed_measurement, second_records);

  std::vector<CollisionRecord> joined = first_records.records;
  joined.insert(joined.end(), second_records.records.begin(), second_records.records.end());
  ASSERT_EQ(joined.size(), straight_records.records.size());
  for (std::size_t k = 0; k < joined.size(); ++k)
    EXPECT_TRUE(same(joined[k], straight_records.records[k])) << k;
  const Summary a = straight_measurement.summary(), b = resumed_measurement.summary();
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    EXPECT_EQ(a.observables[k].mean, b.observables[k].mean) << name(static_cast<Observable>(k));
    EXPECT_EQ(a.observables[k].standard_error, b.observables[k].standard_error);
    // The drift series are part of the state: the same test, to the bit.
    const DriftTest &x = a.observables[k].drift, &y = b.observables[k].drift;
    EXPECT_TRUE(x.stationary.has_value()) << name(static_cast<Observable>(k));
    EXPECT_EQ(x.stationary, y.stationary);
    EXPECT_TRUE(x.z == y.z || (std::isnan(x.z) && std::isnan(y.z)));
  }
  EXPECT_EQ(a.g0.mean, b.g0.mean);
  EXPECT_EQ(a.g0.standard_error, b.g0.standard_error);
  EXPECT_EQ(a.g0_window.rung, b.g0_window.rung);
  EXPECT_EQ(a.g0_window.g0, b.g0_window.g0);
  EXPECT_EQ(a.g0_fit.mean, b.g0_fit.mean);
  EXPECT_EQ(a.g0_fit.drift.z, b.g0_fit.drift.z);
  EXPECT_EQ(a.gr_g, b.gr_g);
  EXPECT_EQ(straight.particles().x, resumed.particles().x);
  EXPECT_EQ(straight.particles().omega, resumed.particles().omega);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Checkpoint,
                         ::testing::Values(test_support::Named<Scene (*)()>{"seed", &scene},
                                           test_support::Named<Scene (*)()>{
                                               "two_sizes_hertz_spring", &spring_scene}),
                         test_support::by_name);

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

namespace spinshear::engine {
namespace {

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (unsigned char c : text) hash = (hash ^ c) * 0x100000001b3ull;
  return hash;
}

// The layout of each format, as checkpoint_layout() writes it down: a change of the fields,
// their order or their types must come with a new kFormatVersion and a new line here.
TEST(CheckpointLayout, ChangesOnlyWithTheFormatVersion) {
  const std::map<std::uint32_t, std::uint64_t> layouts = {{4, 0x6325c443b9517695ull}};
  const std::string layout = checkpoint_layout();
  const auto known = layouts.find(checkpoint_format_version());
  ASSERT_NE(known, layouts.end()) << "no fingerprint for format " << checkpoint_format_version();
  EXPECT_EQ(fnv1a(layout), known->second)
      << "the checkpoint layout changed without a new format version; the layout is now\n"
      << layout << "\nwith the fingerprint 0x" << std::hex << fnv1a(layout);
}

TEST(Checkpoint, Crc32cIsTheCastagnoliChecksum) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32c(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0xE3069283u);
}

// Two identical runs write identical bytes: every field is written by itself, no padding.
TEST(Checkpoint, IdenticalRunsWriteIdenticalBytes) {
  for (const Scene& s : {scene(), spring_scene()}) {
    std::vector<std::vector<std::uint8_t>> blobs;
    for (int copy = 0; copy < 2; ++copy) {
      Recorder recorder;
      Simulation sim(s);
      Measurement measurement(sim);
      RunHooks hooks;
      hooks.collisions = &recorder;
      hooks.should_pause = [](std::uint64_t step) { return step == 2000; };
      EXPECT_FALSE(run_protocol(sim, measurement, protocol(), hooks));
      blobs.push_back(save_checkpoint(sim, measurement));
    }
    EXPECT_EQ(blobs[0], blobs[1]);
  }
}

// A flipped bit anywhere is caught by the CRC and the simulation is left as it was.
TEST(Checkpoint, AnyFlippedBitIsRefused) {
  Recorder recorder;
  const std::vector<std::uint8_t> bytes = paused_checkpoint(spring_scene(), recorder);
  Simulation target(spring_scene());
  Measurement measurement(target);
  const Particles before = target.particles();
  for (std::size_t k = 0; k < bytes.size(); k += 1 + bytes.size() / 211) {
    std::vector<std::uint8_t> flipped = bytes;
    flipped[k] ^= static_cast<std::uint8_t>(1u << (k % 8));
    EXPECT_THROW(restore_checkpoint(flipped, target, measurement, &recorder), CheckpointError)
        << "byte " << k;
  }
  EXPECT_EQ(target.step_count(), 0u);
  EXPECT_EQ(target.particles().x, before.x);
  EXPECT_EQ(measurement.samples(), 0u);
}

// A changed field with a recomputed CRC (a mutated blob) is refused by its name: every value
// read is checked (a flag of 4, a position off the box, a sample count that does not add up).
TEST(Checkpoint, EveryFieldReadIsChecked) {
  Recorder recorder;
  const std::vector<std::uint8_t> bytes = paused_checkpoint(spring_scene(), recorder);
  const std::vector<CheckpointField> fields = checkpoint_fields(bytes);
  auto mutate = [&](const std::string& field, std::size_t occurrence, auto change,
                    const std::string& message) {
    std::size_t seen = 0;
    for (const CheckpointField& f : fields) {
      if (f.name != field || seen++ != occurrence) continue;
      std::vector<std::uint8_t> mutated = bytes;
      change(mutated.data() + f.offset, f.size);
      const std::uint32_t crc = crc32c(mutated.data(), mutated.size() - 4);
      std::memcpy(mutated.data() + mutated.size() - 4, &crc, 4);
      Simulation target(spring_scene());
      Measurement measurement(target);
      try {
        restore_checkpoint(mutated, target, measurement, &recorder);
        ADD_FAILURE() << field << ": the mutated checkpoint was accepted";
      } catch (const CheckpointError& e) {
        EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      }
      EXPECT_EQ(target.step_count(), 0u);
      return;
    }
    ADD_FAILURE() << "no field " << field;
  };
  auto set_byte = [](std::uint8_t value) {
    return [value](std::uint8_t* p, std::size_t) { *p = value; };
  };
  auto set_double = [](double value) {
    return [value](std::uint8_t* p, std::size_t) { std::memcpy(p, &value, sizeof value); };
  };
  mutate("has_pending", 3, set_byte(4), "has_pending is 4, not 0 or 1");
  mutate("tracking", 0, set_byte(2), "tracking is 2, not 0 or 1");
  mutate("ignored", 0, set_byte(7), "ignored is 7, not 0 or 1");
  mutate("x", 0, set_double(1e9), "lies outside the box");
  mutate("vx", 0, set_double(std::nan("")), "not finite");
  mutate("history_values", 0, set_double(INFINITY), "memory is not finite");
  mutate("count", 0, set_double(0.0), "samples, the window");
  mutate(
      "samples", 0, [](std::uint8_t* p, std::size_t) { p[6] ^= 1; }, "samples, the window");
  mutate(
      "i", 0, [](std::uint8_t* p, std::size_t) { std::memset(p, 0xff, 4); },
      "an open collision is out of range");
}

// Formats 2 and 3 (earlier builds: raw structs, 31 observables, no radii, no memory; 3 with the
// drift series and the contact-value ladder after them) are read and migrated: a run resumed
// from them continues bit for bit.
std::vector<std::uint8_t> raw_format(std::uint32_t version, const Simulation& sim,
                                     const Measurement& measurement) {
  std::vector<std::uint8_t> out;
  auto put = [&out](const auto& value) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    out.insert(out.end(), p, p + sizeof value);
  };
  auto put_vector = [&](const auto& values) {
    put(static_cast<std::uint64_t>(values.size()));
    for (const auto& v : values) put(v);
  };
  for (char c : std::string("SPSHCKPT")) put(c);
  put(version);
  const Scene& s = sim.scene();
  put_vector(std::vector<double>{s.nu, s.mu, s.gamma_dot, s.tau, s.box, s.dt,
                                 static_cast<double>(s.seed), 0.0, s.effective_velocity_noise(),
                                 static_cast<double>(s.particle_count())});
  const EngineState e = sim.save_state();
  put(e.step);
  for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy,
                     &Particles::omega, &Particles::fx, &Particles::fy, &Particles::torque})
    put_vector(e.particles.*field);
  put_vector(e.pair_first);
  put_vector(e.pair_second);
  put_vector(e.peculiar_dx);
  put_vector(e.peculiar_dy);
  put(e.max_peculiar_sq);
  put(e.list_build_step);
  put(e.list_builds);
  put_vector(e.storage_ids);
  put(static_cast<std::uint8_t>(e.tracking));
  put_vector(e.pair_slot);
  put(static_cast<std::uint64_t>(e.open_collisions.size()));
  for (const OpenCollision& c : e.open_collisions) {
    put(c.i);
    put(c.j);
    put(c.first_step);
    put(c.pre);
    put(c.max_overlap);
    put(c.interference);
    put(static_cast<std::uint8_t>(c.ignored));
    for (int pad = 0; pad < 3; ++pad) put(std::uint8_t{0xAB});
  }
  put_vector(e.free_slots);
  const MeasurementState& m = measurement.state();
  auto put_levels = [&](const OnlineBlocking& blocking) {
    put(static_cast<std::uint64_t>(blocking.levels().size()));
    for (const OnlineBlocking::Level& level : blocking.levels()) {
      put(level.sum);
      put(level.sum_sq);
      put(level.count);
      put(level.pending);
      put(static_cast<std::uint8_t>(level.has_pending));
      for (int pad = 0; pad < 7; ++pad) put(std::uint8_t{0xCD});
    }
  };
  for (const OnlineBlocking& blocking : m.blocking) put_levels(blocking);
  put_levels(m.g0_blocking);
  put_vector(m.gr_counts);
  put(m.gr_samples);
  put(m.samples);
  put(m.max_overlap);
  put_vector(m.profile_vx);
  put_vector(m.profile_omega);
  put_vector(m.profile_count);
  if (version < 3) return out;
  auto put_drift = [&](const DriftSeries& series) {
    put_vector(series.block_sums());
    put(series.pending());  // 24 bytes, no padding
  };
  for (const DriftSeries& series : m.drift) put_drift(series);
  put_drift(m.g0_drift);
  const ContactValueState& ladder = measurement.contact().state();
  put_vector(ladder.counts);
  for (const OnlineBlocking& blocking : ladder.blocking) put_levels(blocking);
  for (const DriftSeries& series : ladder.drift) put_drift(series);
  put(ladder.evaluations);
  return out;
}

class EarlierFormat : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(EarlierFormat, IsMigrated) {
  const std::uint32_t version = GetParam();
  Recorder straight_records;
  Simulation straight(scene());
  Measurement straight_measurement(straight);
  run_to_end(straight, straight_measurement, straight_records);

  Recorder records;
  std::vector<std::uint8_t> old_bytes = paused_checkpoint(
      scene(), records, 2730, [version](const Simulation& sim, const Measurement& m) {
        return raw_format(version, sim, m);
      });
  Simulation resumed(scene());
  Measurement resumed_measurement(resumed);
  restore_checkpoint(old_bytes, resumed, resumed_measurement, &records);
  run_to_end(resumed, resumed_measurement, records);
  EXPECT_EQ(resumed.particles().x, straight.particles().x);
  ASSERT_EQ(records.records.size(), straight_records.records.size());
  for (std::size_t k = 0; k < records.records.size(); ++k) {
    const CollisionRecord &a = records.records[k], &b = straight_records.records[k];
    EXPECT_TRUE(a.i == b.i && a.j == b.j && a.last_step == b.last_step &&
                a.max_overlap == b.max_overlap)
        << k;
  }
  const Summary a = straight_measurement.summary(), b = resumed_measurement.summary();
  for (std::size_t k = 0; k < kObservableCount; ++k)
    EXPECT_EQ(a.observables[k].mean, b.observables[k].mean) << name(static_cast<Observable>(k));
  EXPECT_EQ(a.g0_fit.mean, b.g0_fit.mean);
  if (version >= 3) {  // the drift tests and the ladder's g0 continue as if never interrupted
    EXPECT_EQ(a.g0.mean, b.g0.mean);
    EXPECT_EQ(a.g0_window.window, b.g0_window.window);
    for (std::size_t k = 0; k < kObservableCount; ++k) {
      const DriftTest &x = a.observables[k].drift, &y = b.observables[k].drift;
      EXPECT_TRUE(x.stationary.has_value()) << name(static_cast<Observable>(k));
      EXPECT_EQ(x.stationary, y.stationary) << name(static_cast<Observable>(k));
      EXPECT_TRUE(x.z == y.z || (std::isnan(x.z) && std::isnan(y.z)))
          << name(static_cast<Observable>(k));
    }
  } else {  // format 2 held neither: the window has no drift test and no ladder g0
    EXPECT_TRUE(std::isnan(b.g0.mean));
    for (const BlockEstimate& e : b.observables) EXPECT_FALSE(e.drift.stationary.has_value());
    EXPECT_FALSE(b.g0_fit.drift.stationary.has_value());
  }

  old_bytes[9] = 9;  // a format this build does not know is refused by its number
  try {
    restore_checkpoint(old_bytes, resumed, resumed_measurement, &records);
    FAIL() << "an unknown format was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("is not supported (this build reads formats 1 to 4)"),
              std::string::npos)
        << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Checkpoint, EarlierFormat, ::testing::Values(2u, 3u),
                         [](const ::testing::TestParamInfo<std::uint32_t>& format) {
                           return "Format" + std::to_string(format.param);
                         });

}  // namespace
}  // namespace spinshear::engine
