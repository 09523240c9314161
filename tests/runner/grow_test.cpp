// Error-targeted windows and runs that grow: a window continued from a complete run's final
// state gives the store the longer run makes in one go, and a targeted window stops at the
// first chunk boundary where every target is met, or at its cap.
#include <gtest/gtest.h>

#include <set>

#include "spinshear/engine/protocol.hpp"
#include "spinshear/engine/statistics.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"
#include "spinshear/schema/window_target.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using runner::execute_run;
using runner::ExecuteOptions;
using runner::RunOutcome;
using test_support::dump;
using test_support::scalar;
using test_support::TempDir;

// Every row of the run but the bookkeeping of its sessions (clock, host, version) and its
// segments: what must be identical between a grown run and the run made in one go.
std::vector<std::string> physics_rows(const std::filesystem::path& file) {
  std::vector<std::string> all = test_support::results_of(file);
  const std::set<std::string> bookkeeping = {
      "sessions", "wall_seconds", "cpu_seconds", "code_version",
      "host",     "started_at",   "finished_at", "particle_steps_per_second"};
  std::string columns;
  for (const std::string& name : dump(file, "SELECT name FROM pragma_table_info('runs')"))
    if (!bookkeeping.contains(name)) columns += (columns.empty() ? "" : ", ") + name;
  for (const std::string& sql :
       {"SELECT " + columns + " FROM runs", std::string("SELECT * FROM snapshots ORDER BY step"),
        std::string("SELECT run, step, last_collision_id, samples, engine_state, final FROM "
                    "checkpoints")}) {
    all.push_back("-- " + sql);
    for (auto& row : dump(file, sql)) all.push_back(std::move(row));
  }
  return all;
}

RunSpec with_frames(RunSpec spec) {
  spec.snapshot_every = 1000;  // the end of the shorter window (step 10000) is a frame's step
  return spec;
}

TEST(GrowingRuns, AWindowContinuedFromItsFinalStateEqualsTheLongerRunMadeInOneGo) {
  TempDir dir;
  const RunSpec shorter = with_frames(test_support::small_spec(0.5));
  const RunSpec longer = with_frames(test_support::small_spec(1.0));
  ASSERT_EQ(shorter.id(), longer.id()) << "the window is not part of the identity";
  const auto one_go = dir / "one_go.sqlite";
  ASSERT_EQ(execute_run(longer, one_go).outcome, RunOutcome::completed);

  const auto grown = dir / "grown.sqlite";
  const runner::RunResult first = execute_run(shorter, grown);
  ASSERT_EQ(first.outcome, RunOutcome::completed);
  const std::string end = std::to_string(first.steps);
  EXPECT_EQ(scalar(grown, "SELECT step, final FROM checkpoints"), end + "|1");
  const std::string first_collisions = scalar(grown, "SELECT count(*) FROM collisions");
  // Grows, and is interrupted once on the way: the resumed growth ends the same.
  ExecuteOptions stop_once;
  int polls = 0;
  stop_once.stop_requested = [&polls] { return ++polls == 60; };
  std::vector<std::string> notices;
  stop_once.on_notice = [&notices](const std::string& n) { notices.push_back(n); };
  const runner::RunResult interrupted = execute_run(longer, grown, stop_once);
  ASSERT_EQ(interrupted.outcome, RunOutcome::interrupted);
  EXPECT_EQ(interrupted.resumed_from_step, first.steps);
  ASSERT_FALSE(notices.empty());
  EXPECT_NE(notices[0].find("growing run " + longer.id()), std::string::npos) << notices[0];
  EXPECT_EQ(scalar(grown, "SELECT status, count(*) FROM runs"), "interrupted|1");
  EXPECT_EQ(scalar(grown, "SELECT count(*) FROM summaries"), "0");
  const runner::RunResult second = execute_run(longer, grown);
  ASSERT_EQ(second.outcome, RunOutcome::completed);

  const auto grown_rows = physics_rows(grown), one_go_rows = physics_rows(one_go);
  ASSERT_EQ(grown_rows.size(), one_go_rows.size());
  for (std::size_t k = 0; k < grown_rows.size(); ++k)
    ASSERT_EQ(grown_rows[k], one_go_rows[k]) << "row " << k;
  EXPECT_GT(std::stoi(scalar(grown, "SELECT count(*) FROM collisions")),
            std::stoi(first_collisions));
  EXPECT_EQ(dump(grown, "SELECT segment, first_step, last_step, measure_steps FROM run_segments"),
            (std::vector<std::string>{"1|0|" + end + "|5000", "2|" + end + "|15000|10000"}));
  EXPECT_EQ(scalar(one_go, "SELECT segment, first_step, last_step FROM run_segments"), "1|0|15000");
  EXPECT_EQ(scalar(grown, "SELECT sessions FROM runs"), "3");
  // The same window again (or a shorter one) is complete: nothing runs.
  EXPECT_EQ(execute_run(longer, grown).outcome, RunOutcome::already_complete);
  EXPECT_EQ(execute_run(shorter, grown).outcome, RunOutcome::already_complete);
  EXPECT_EQ(physics_rows(grown), physics_rows(one_go));
}

TEST(GrowingRuns, AStoreOfTheOlderIdentityIsTheSameRunButCannotGrow) {
  TempDir dir;
  const RunSpec spec = test_support::small_spec(0.5);
  const auto file = dir / "old.sqlite";
  execute_run(spec, file);
  // What a store of identity version 1 holds: the window in its canonical text and id, and no
  // final state.
  test_support::raw_execute(file, "UPDATE runs SET run_id = '" + spec.legacy_id() +
                                      "', canonical = '" + spec.legacy_canonical() +
                                      "'; DELETE FROM checkpoints;");
  const auto before = test_support::results_of(file);
  EXPECT_EQ(execute_run(spec, file).outcome, RunOutcome::already_complete);
  try {
    execute_run(test_support::small_spec(1.0), file);
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("made by an older spinshear"), std::string::npos) << message;
    EXPECT_NE(message.find("measure_steps (stored 5000, now 10000)"), std::string::npos) << message;
    EXPECT_NE(message.find("cannot grow"), std::string::npos) << message;
  }
  EXPECT_EQ(test_support::results_of(file), before);
}

RunSpec targeted(const std::string& targets) {
  RunSpec spec = test_support::small_spec(0.2);  // the minimum: 2000 steps
  spec.target.relative_error = parse_target_errors(targets);
  spec.target.max_measure_steps = 10000;
  return spec;
}

TEST(TargetedWindows, StopAtTheFirstChunkBoundaryWhereEveryTargetIsMet) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = targeted("Phi=0.2,sigma_plus=0.2");
  const runner::RunResult r = execute_run(spec, file);
  ASSERT_EQ(r.outcome, RunOutcome::completed);
  ASSERT_TRUE(r.target_met.has_value());
  EXPECT_TRUE(*r.target_met);
  const std::uint64_t minimum = spec.protocol.measure_steps, si = spec.protocol.sample_interval;
  const std::uint64_t chunk = target_chunk_steps(minimum, si);
  EXPECT_EQ(chunk, 500u);
  EXPECT_LT(r.measured_steps, spec.target.max_measure_steps);
  EXPECT_GE(r.measured_steps, minimum);
  EXPECT_EQ((r.measured_steps - minimum) % chunk, 0u);
  EXPECT_EQ(scalar(file,
                   "SELECT measure_steps, max_measure_steps, target_error, target_met FROM "
                   "runs"),
            std::to_string(r.measured_steps) + "|10000|Phi=0.2,sigma_plus=0.2|1");
  // From the stored samples: the blocking the summaries use, checked at every chunk boundary.
  std::vector<std::string> phi = dump(file, "SELECT Phi FROM samples ORDER BY step");
  std::vector<std::string> sigma = dump(file, "SELECT sigma_plus FROM samples ORDER BY step");
  ASSERT_EQ(phi.size(), r.measured_steps / si);
  engine::OnlineBlocking phi_blocks, sigma_blocks;
  std::uint64_t first_met = 0;
  for (std::size_t k = 0; k < phi.size(); ++k) {
    phi_blocks.add(std::stod(phi[k]));  // hexadecimal floats: exact
    sigma_blocks.add(std::stod(sigma[k]));
    const std::uint64_t window = (k + 1) * si;
    if (window < minimum || (window - minimum) % chunk != 0 || first_met) continue;
    auto met = [](const engine::BlockEstimate& e, double target) {
      return e.converged && e.standard_error / std::abs(e.mean) <= target;
    };
    if (met(phi_blocks.estimate(), 0.2) && met(sigma_blocks.estimate(), 0.2)) first_met = window;
  }
  EXPECT_EQ(first_met, r.measured_steps);
  // The stored summary meets the targets, with converged estimates.
  for (const char* name : {"Phi", "sigma_plus"}) {
    const std::string row = scalar(file, std::string("SELECT converged, abs(stderr / mean) <= 0.2 "
                                                     "FROM summaries WHERE observable = '") +
                                             name + "'");
    EXPECT_EQ(row, "1|1") << name;
  }
}

TEST(TargetedWindows, AnUnreachableTargetEndsAtTheCapAndATighterTargetGrowsToTheOneGoRun) {
  TempDir dir;
  const RunSpec loose = targeted("Phi=0.5"), tight = targeted("Phi=0.5,sigma_plus=1e-6");
  const auto one_go = dir / "one_go.sqlite";
  const runner::RunResult capped = execute_run(tight, one_go);
  ASSERT_TRUE(capped.target_met.has_value());
  EXPECT_FALSE(*capped.target_met);
  EXPECT_EQ(capped.measured_steps, tight.target.max_measure_steps);
  EXPECT_EQ(scalar(one_go, "SELECT measure_steps, target_met FROM runs"), "10000|0");

  const auto grown = dir / "grown.sqlite";
  const runner::RunResult first = execute_run(loose, grown);
  ASSERT_TRUE(first.target_met.value_or(false));
  ASSERT_LT(first.measured_steps, loose.target.max_measure_steps);
  const runner::RunResult second = execute_run(tight, grown);
  EXPECT_EQ(second.outcome, RunOutcome::completed);
  EXPECT_EQ(second.resumed_from_step, first.steps);
  EXPECT_EQ(physics_rows(grown), physics_rows(one_go));
  EXPECT_EQ(dump(grown, "SELECT segment, target_error, target_met FROM run_segments"),
            (std::vector<std::string>{"1|Phi=0.5|1", "2|Phi=0.5,sigma_plus=1e-06|0"}));
  // A looser target than the stored one is met by the stored run: nothing runs.
  EXPECT_EQ(execute_run(loose, grown).outcome, RunOutcome::already_complete);
}

TEST(TargetedWindows, TheTargetTextIsReadAndRefusedByName) {
  EXPECT_EQ(target_text(parse_target_errors(" sigma_plus = 0.02 , Phi=0.03")),
            "Phi=0.03,sigma_plus=0.02");
  EXPECT_EQ(parse_target_errors("g0=0.5").at("g0"), 0.5);
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"sigmaplus=0.02", "did you mean sigma_plus?"},
           {"sigma_plus=1", "target_error.sigma_plus must be a relative standard error in (0, 1)"},
           {"sigma_plus=0", "in (0, 1), got '0'"},
           {"sigma_plus=0.1,sigma_plus=0.2", "names sigma_plus twice"},
           {"", "at least one observable"},
           {"sigma_plus", "observable=fraction"}}) {
    try {
      parse_target_errors(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const engine::SceneError& e) {
      EXPECT_EQ(e.key(), "target_error");
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(next_check_steps(0, 2000, 10000, 20), 2000u);
  EXPECT_EQ(next_check_steps(2000, 2000, 10000, 20), 2500u);
  EXPECT_EQ(next_check_steps(2100, 2000, 10000, 20), 2500u);
  EXPECT_EQ(next_check_steps(9900, 2000, 10000, 20), 10000u);
  EXPECT_EQ(next_check_steps(2000, 2000, 2100, 20), 2100u);
}

}  // namespace
}  // namespace spinshear::schema
