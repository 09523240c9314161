// warmup_strain = "auto" (physics.md §13): a window in which σ_+, p or T_t drift becomes warm-up
// and the next window starts where it ended, until one passes or the warm-up would pass its
// cap. The window kept is measured exactly as after a warm-up of that length given as a number,
// its records alone are stored, an interrupted run resumes to the uninterrupted store, and
// "auto" is an identity of its own.
#include <gtest/gtest.h>

#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/parameters.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using test_support::scalar;
using test_support::TempDir;

// A small sheared box whose first windows (strain 2-3, 3-4, ...) drift in T_t and the stresses
// (the slow fluctuations of 130 disks), with windows of strain 1; measured, it passes at strain 6.
schema::GivenValues auto_scene(double cap = 8.0) {
  return {{"nu", 0.6},
          {"mu", 0.3},
          {"restitution", 0.9},
          {"box", 20.0},
          {"gamma_dot", 1e-2},
          {"velocity_noise", 0.02},
          {"warmup_strain", std::string("auto")},
          {"measure_strain", 1.0},
          {"max_warmup_strain", cap},
          {"sample_interval", std::uint64_t{10}},
          {"record.collisions", true},
          {"record.samples", true}};
}

void expect_same_window(const engine::Summary& a, const engine::Summary& b) {
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const std::string name(engine::name(static_cast<engine::Observable>(k)));
    EXPECT_EQ(a.observables[k].mean, b.observables[k].mean) << name;
    EXPECT_EQ(a.observables[k].standard_error, b.observables[k].standard_error) << name;
    EXPECT_EQ(a.observables[k].drift.z, b.observables[k].drift.z) << name;
  }
  EXPECT_EQ(a.g0.mean, b.g0.mean);
  EXPECT_EQ(a.samples, b.samples);
}

TEST(AutoWarmup, ADriftingWindowBecomesWarmUpUntilOnePasses) {
  TempDir dir;
  const auto file = dir / "auto.sqlite";
  const schema::RunSpec spec = schema::resolve(auto_scene()).spec;
  ASSERT_TRUE(spec.auto_warmup.active);
  const std::uint64_t first = spec.protocol.warmup_steps, window = spec.protocol.measure_steps;
  EXPECT_EQ(first, 20000u);  // strain 2 at γ̇ Δt = 1e-4
  EXPECT_EQ(spec.auto_warmup.max_warmup_steps, 80000u);
  std::vector<std::string> notices;
  ExecuteOptions options;
  options.on_notice = [&notices](const std::string& n) { notices.push_back(n); };
  const RunResult result = execute_run(spec, file, options);
  ASSERT_EQ(result.outcome, RunOutcome::completed);

  // Windows drifted, each became warm-up, and the one kept passes on σ_+, p and T_t.
  ASSERT_GE(result.windows_restarted, 1u);
  // A notice per window that drifted, and none else: the rows of the windows discarded freed
  // pages the next window's rows filled, so the store had nothing to compact
  // (compact_store.hpp).
  ASSERT_EQ(notices.size(), result.windows_restarted);
  for (const std::string& notice : notices)
    EXPECT_NE(notice.find("so it becomes warm-up"), std::string::npos) << notice;
  EXPECT_FALSE(result.compacted.has_value());
  EXPECT_EQ(result.warmup_steps, first + result.windows_restarted * window);
  EXPECT_LE(result.warmup_steps, spec.auto_warmup.max_warmup_steps);
  EXPECT_EQ(result.steps, result.warmup_steps + window);
  using O = engine::Observable;
  for (const O o : {O::sigma_plus, O::pressure, O::T_t})
    EXPECT_TRUE(result.summary[o].drift.stationary.value_or(false)) << engine::name(o);

  // The store records the warm-up taken, and the records of the window kept only.
  const std::string warmup = std::to_string(result.warmup_steps);
  EXPECT_EQ(scalar(file, "SELECT warmup_steps, warmup_auto, max_warmup_steps FROM runs"),
            warmup + "|1|80000");
  EXPECT_EQ(scalar(file, "SELECT stationary FROM run_stationarity"), "1");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM samples"), std::to_string(window / 10));
  EXPECT_EQ(scalar(file, "SELECT min(step) FROM samples"),
            std::to_string(result.warmup_steps + 10));
  EXPECT_NE(scalar(file, "SELECT count(*) FROM collisions"), "0");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM collisions WHERE first_step < " + warmup), "0");

  // That warm-up given as a number measures the same window, bit for bit: another run id.
  schema::RunSpec fixed = spec;
  fixed.auto_warmup = {};
  fixed.protocol.warmup_steps = result.warmup_steps;
  EXPECT_NE(fixed.id(), spec.id());
  const RunResult same = execute_run(fixed, dir / "fixed.sqlite");
  EXPECT_EQ(same.windows_restarted, 0u);
  expect_same_window(same.summary, result.summary);
  EXPECT_EQ(scalar(dir / "fixed.sqlite", "SELECT count(*) FROM collisions"),
            scalar(file, "SELECT count(*) FROM collisions"));

  // Without a store (and without records, which change no result) the same warm-up and window.
  schema::RunSpec plain = spec;
  plain.record.collisions = plain.record.samples = false;
  const RunResult unstored = simulate(plain);
  EXPECT_EQ(unstored.warmup_steps, result.warmup_steps);
  expect_same_window(unstored.summary, result.summary);
}

TEST(AutoWarmup, ResumesAfterEveryInterruptionToTheUninterruptedStore) {
  TempDir dir;
  const schema::RunSpec spec = schema::resolve(auto_scene()).spec;
  const auto reference = dir / "reference.sqlite";
  ExecuteOptions once;
  once.checkpoint_seconds = 0;
  execute_run(spec, reference, once);

  // Stops every 700 to 1200 samples: inside windows that drift, at a restart, in the last one.
  const auto file = dir / "interrupted.sqlite";
  ExecuteOptions options;
  options.checkpoint_every_steps = 3000;
  int polls = 0, sessions = 0;
  options.stop_requested = [&] { return ++polls == 700 + (sessions * 170) % 500; };
  for (;;) {
    polls = 0;
    const RunResult r = execute_run(spec, file, options);
    ++sessions;
    if (r.outcome == RunOutcome::completed) break;
    ASSERT_EQ(r.outcome, RunOutcome::interrupted);
    ASSERT_LT(sessions, 40);
  }
  EXPECT_GT(sessions, 3);
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
}

TEST(AutoWarmup, AtTheCapTheLastWindowIsKeptAndSaysItDrifts) {
  // A cap at the first window's warm-up: the drifting first window cannot become warm-up.
  TempDir dir;
  const auto file = dir / "capped.sqlite";
  const schema::RunSpec spec = schema::resolve(auto_scene(2.0)).spec;
  const RunResult result = execute_run(spec, file);
  EXPECT_EQ(result.windows_restarted, 0u);
  EXPECT_EQ(result.warmup_steps, spec.protocol.warmup_steps);
  EXPECT_FALSE(result.summary[engine::Observable::T_t].drift.stationary.value_or(true));
  EXPECT_EQ(scalar(file, "SELECT stationary FROM run_stationarity"), "0");
}

TEST(AutoWarmup, IsAnIdentityOfItsOwnThatHoldsItsCapAndItsWindow) {
  const schema::RunSpec a = schema::resolve(auto_scene()).spec;
  const std::string text = a.canonical();
  EXPECT_TRUE(test_support::contains(text, "warmup_steps=auto\n")) << text;
  EXPECT_TRUE(test_support::contains(text, "max_warmup_steps=80000\n")) << text;
  EXPECT_TRUE(test_support::contains(text, "measure_steps=10000\n")) << text;
  // Another cap, another window: other runs (the window is the auto warm-up's chunk).
  EXPECT_NE(schema::resolve(auto_scene(9.0)).spec.id(), a.id());
  schema::GivenValues longer = auto_scene();
  longer["measure_strain"] = 2.0;
  EXPECT_NE(schema::resolve(longer).spec.id(), a.id());
  // The same scene with a warm-up given as a number keeps the text it always had.
  schema::GivenValues numbered = auto_scene();
  numbered["warmup_strain"] = 2.0;
  numbered.erase("max_warmup_strain");
  const std::string fixed = schema::resolve(numbered).spec.canonical();
  EXPECT_TRUE(test_support::contains(fixed, "warmup_steps=20000\n")) << fixed;
  EXPECT_FALSE(test_support::contains(fixed, "max_warmup_steps")) << fixed;
  EXPECT_FALSE(test_support::contains(fixed, "measure_steps")) << fixed;

  // A campaign file says it as a string, and gives the run simulate gives.
  const Campaign c = test_support::parse(
      "[campaign]\nseed = 1\n[scene]\nbox = 20\ngamma_dot = 0.01\nwarmup_strain = \"auto\"\n"
      "max_warmup_strain = 8\n[grid]\nnu = [0.6]\n");
  ASSERT_EQ(c.runs.size(), 1u);
  EXPECT_TRUE(c.runs[0].spec.auto_warmup.active);
  EXPECT_TRUE(test_support::contains(c.runs[0].spec.canonical(), "warmup_steps=auto\n"));
}

TEST(AutoWarmup, StatusAndTablesWarnAboutAWindowThatDrifts) {
  // Two runs of the scene above: "auto" with a cap at the first window (its window drifts in
  // T_t and stays) and "auto" with room to find a stationary window.
  test_support::TempDir dir("spinshear-auto");
  const auto file = dir.path() / "drift.toml";
  test_support::write_text(
      file,
      "[campaign]\nname = \"drift\"\nseed = 11\n[scene]\nnu = 0.6\nmu = 0.3\n"
      "restitution = 0.9\nbox = 20\ngamma_dot = 0.01\nvelocity_noise = 0.02\n"
      "warmup_strain = \"auto\"\nmeasure_strain = 1.0\nsample_interval = 10\n"
      "[[grid]]\nname = \"capped\"\nnu = [0.6]\n[[grid]]\nname = \"free\"\nnu = [0.6]\n"
      "[[override]]\nwhere = { grid = \"capped\" }\nset = { max_warmup_strain = 2.0 }\n"
      "[[override]]\nwhere = { grid = \"free\" }\nset = { max_warmup_strain = 8.0 }\n");
  const auto run = test_support::run_spinshear({"run", file.string(), "--jobs", "2"}, dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto status = test_support::run_spinshear({"status", file.string()}, dir.path());
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_TRUE(test_support::contains(status.out, "window not stationary: T_t (z = ")) << status.out;
  EXPECT_TRUE(test_support::contains(status.out,
                                     "warning: 1 complete run with a window that is not "
                                     "stationary"))
      << status.out;
  const auto db = dir.path() / "drift.runs" / "campaign.sqlite";
  const auto tables = test_support::run_spinshear(
      {"tables", db.string(), "--out", (dir.path() / "tables").string()}, dir.path());
  ASSERT_EQ(tables.exit_code, 0) << tables.err;
  EXPECT_TRUE(test_support::contains(tables.err, "its window is not stationary: ")) << tables.err;
  EXPECT_TRUE(test_support::contains(tables.err, "T_t (z = ")) << tables.err;
  const std::string runs = test_support::read_text(dir.path() / "tables" / "runs.csv");
  EXPECT_TRUE(test_support::contains(runs, "T_t")) << runs;
}

}  // namespace
}  // namespace spinshear::runner
