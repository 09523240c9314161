// The snapshots table: frames at the asked interval and the final state of every complete run,
// bit for bit the engine's state, unchanged by interruptions, merged with the rest.
#include <gtest/gtest.h>

#include "spinshear/engine/protocol.hpp"
#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/snapshot_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::dump;
using test_support::scalar;
using test_support::TempDir;

RunSpec snapshot_spec(std::uint64_t every) {
  RunSpec spec = test_support::small_spec(0.6);  // 5000 + 6000 steps, samples every 20
  spec.record = {false, false, true};
  spec.snapshot_every = every;
  return spec;
}

std::vector<std::string> frames_of(const std::filesystem::path& file) {
  return dump(file,
              "SELECT step, time, strain, box, lees_edwards_offset, N, final, hex(x), hex(y), "
              "hex(vx), hex(vy), hex(omega) FROM snapshots ORDER BY run, step");
}

TEST(Snapshots, TheMigrationAddsTheTable) {
  TempDir dir;
  { Store store(dir / "s.sqlite"); }
  EXPECT_EQ(
      scalar(dir / "s.sqlite",
             "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'snapshots'"),
      "1");
}

TEST(Snapshots, ACompleteRunAlwaysKeepsItsFinalStateBitForBit) {
  TempDir dir;
  const RunSpec spec = snapshot_spec(0);
  EXPECT_EQ(spec.canonical().find("record_snapshots"), std::string::npos);  // ids unchanged
  execute_run(spec, dir / "run.sqlite");

  // The same protocol straight on the engine.
  engine::Simulation sim(spec.scene);
  engine::Measurement measurement(sim, spec.measurement);
  ASSERT_TRUE(engine::run_protocol(sim, measurement, spec.protocol));

  Store store(dir / "run.sqlite");
  const auto frames = list_frames(store, 1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].final);
  EXPECT_EQ(frames[0].step, spec.protocol.total_steps());
  const Frame last = read_frame(store, 1, frames[0].step);
  EXPECT_EQ(last.offset, sim.offset());
  EXPECT_EQ(last.box, spec.scene.box);
  EXPECT_EQ(last.strain, sim.box().strain(sim.step_count()));
  EXPECT_EQ(last.particles.x, sim.particles().x);
  EXPECT_EQ(last.particles.y, sim.particles().y);
  EXPECT_EQ(last.particles.vx, sim.particles().vx);
  EXPECT_EQ(last.particles.vy, sim.particles().vy);
  EXPECT_EQ(last.particles.omega, sim.particles().omega);
}

// A store written before disks had sizes (version 8) has no particles table; opened read-only it
// is not migrated, and its frames are read with every radius a (export reads old stores).
TEST(Snapshots, AStoreWithoutTheParticlesTableIsReadWithEveryRadiusA) {
  TempDir dir;
  execute_run(snapshot_spec(0), dir / "run.sqlite");
  Frame now;
  {
    Store store(dir / "run.sqlite", {.read_only = true, .create = false});
    now = read_frame(store, 1, list_frames(store, 1).at(0).step);
  }
  test_support::raw_execute(dir / "run.sqlite", "DROP TABLE particles; PRAGMA user_version = 8;");
  Store old(dir / "run.sqlite", {.read_only = true, .create = false});
  EXPECT_EQ(old.schema_version(), 8);
  const Frame before = read_frame(old, 1, list_frames(old, 1).at(0).step);
  EXPECT_TRUE(before.particles.monodisperse());
  EXPECT_EQ(before.particles.x, now.particles.x);
  EXPECT_EQ(before.particles.omega, now.particles.omega);
}

TEST(Snapshots, FramesComeAtEveryMultipleOfTheInterval) {
  TempDir dir;
  const RunSpec spec = snapshot_spec(1000);
  EXPECT_NE(spec.canonical().find("record_snapshots=1000"), std::string::npos);
  EXPECT_NE(spec.id(), snapshot_spec(0).id());
  execute_run(spec, dir / "run.sqlite");
  const auto steps = dump(dir / "run.sqlite", "SELECT step, final FROM snapshots ORDER BY step");
  std::vector<std::string> expected;
  for (int s = 1000; s <= 11000; s += 1000)
    expected.push_back(std::to_string(s) + (s == 11000 ? "|1" : "|0"));
  EXPECT_EQ(steps, expected);
  // Every frame's offset is the box's at its step.
  Store store(dir / "run.sqlite");
  const engine::LeesEdwardsBox box(spec.scene.box, spec.scene.gamma_dot, spec.scene.dt);
  for (const Frame& f : list_frames(store, 1)) EXPECT_EQ(f.offset, box.offset(f.step));
}

// Frames are taken at sample boundaries (every 20 steps): 2990 -> 3000, 5980 stays, 8970 -> 8980.
TEST(Snapshots, AnIntervalOffTheSampleGridTakesTheNextSampleStep) {
  TempDir dir;
  execute_run(snapshot_spec(2990), dir / "run.sqlite");
  EXPECT_EQ(dump(dir / "run.sqlite", "SELECT step FROM snapshots ORDER BY step"),
            (std::vector<std::string>{"3000", "5980", "8980", "11000"}));
}

TEST(Snapshots, InterruptionsChangeNoFrame) {
  TempDir dir;
  const RunSpec spec = snapshot_spec(700);
  execute_run(spec, dir / "reference.sqlite");
  const auto file = dir / "interrupted.sqlite";
  ExecuteOptions options;
  int polls = 0, sessions = 0;
  options.stop_requested = [&] { return ++polls == 35 + (sessions * 13) % 40; };
  for (;; ++sessions) {
    polls = 0;
    if (execute_run(spec, file, options).outcome == RunOutcome::completed) break;
    ASSERT_LT(sessions, 50);
  }
  EXPECT_GT(sessions, 4);
  EXPECT_EQ(frames_of(file), frames_of(dir / "reference.sqlite"));
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(dir / "reference.sqlite"));
}

TEST(Snapshots, FramesAfterTheCheckpointAreDiscardedOnResume) {
  TempDir dir;
  const RunSpec spec = snapshot_spec(500);
  execute_run(spec, dir / "reference.sqlite");
  const auto file = dir / "run.sqlite";
  ASSERT_EQ(test_support::execute_until_poll(spec, file, 120).outcome, RunOutcome::interrupted);
  // A frame a crashed writer might have left beyond its checkpoint.
  test_support::raw_execute(file,
                            "INSERT INTO snapshots SELECT run, 10500, time, strain, box, "
                            "lees_edwards_offset, N, 0, y, x, vx, vy, omega FROM snapshots "
                            "WHERE step = 500");
  EXPECT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);
  EXPECT_EQ(frames_of(file), frames_of(dir / "reference.sqlite"));
}

TEST(Snapshots, AreMergedWithTheRest) {
  TempDir dir;
  execute_run(snapshot_spec(3000), dir / "a.sqlite");
  RunSpec other = snapshot_spec(0);
  other.scene.seed = 12;
  execute_run(other, dir / "b.sqlite");
  Store campaign(dir / "campaign.sqlite");
  merge_store(campaign, dir / "a.sqlite");
  merge_store(campaign, dir / "b.sqlite");
  EXPECT_EQ(scalar(dir / "campaign.sqlite", "SELECT count(*) FROM snapshots"), "5");
  std::vector<std::string> expected = frames_of(dir / "a.sqlite");
  for (auto& row : frames_of(dir / "b.sqlite")) expected.push_back(row);
  EXPECT_EQ(frames_of(dir / "campaign.sqlite"), expected);
}

TEST(Snapshots, NeedAStore) {
  try {
    simulate(snapshot_spec(100));
    FAIL() << "snapshots without a store";
  } catch (const engine::SceneError& e) {
    EXPECT_EQ(e.key(), "record");
  }
}

}  // namespace
}  // namespace spinshear::schema
