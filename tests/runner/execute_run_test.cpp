// execute_run: a run goes into a store completely, only what is recorded is computed, and an
// interrupted run resumes to exactly the store an uninterrupted run writes.
#include "spinshear/runner/execute_run.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/engine/protocol.hpp"
#include "spinshear/schema/run_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::dump;
using test_support::scalar;
using test_support::TempDir;

void expect_same_summary(const engine::Summary& a, const engine::Summary& b) {
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    const std::string name(engine::name(static_cast<engine::Observable>(k)));
    EXPECT_EQ(a.observables[k].mean, b.observables[k].mean) << name;
    EXPECT_EQ(a.observables[k].standard_error, b.observables[k].standard_error) << name;
    EXPECT_EQ(a.observables[k].blocks, b.observables[k].blocks) << name;
    EXPECT_EQ(a.observables[k].block_length, b.observables[k].block_length) << name;
    EXPECT_EQ(a.observables[k].converged, b.observables[k].converged) << name;
  }
  EXPECT_EQ(a.g0.mean, b.g0.mean);
  EXPECT_EQ(a.g0.standard_error, b.g0.standard_error);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.gr_samples, b.gr_samples);
  EXPECT_EQ(a.max_overlap, b.max_overlap);
  EXPECT_EQ(a.profile_deviation, b.profile_deviation);
  EXPECT_EQ(a.gr_g, b.gr_g);
  ASSERT_EQ(a.profile.size(), b.profile.size());
  for (std::size_t k = 0; k < a.profile.size(); ++k) {
    EXPECT_EQ(a.profile[k].velocity_x, b.profile[k].velocity_x);
    EXPECT_EQ(a.profile[k].omega, b.profile[k].omega);
    EXPECT_EQ(a.profile[k].nu, b.profile[k].nu);
  }
}

TEST(ExecuteRun, WritesTheWholeRun) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  RunSpec spec = test_support::small_spec();
  spec.scene.tau = 2e-4;
  spec.torque_form = TorqueForm::tau_scaled;
  const RunResult result = execute_run(spec, file);
  ASSERT_EQ(result.outcome, RunOutcome::completed);
  EXPECT_EQ(result.run_id, spec.id());
  const std::uint64_t total = spec.protocol.total_steps();
  EXPECT_EQ(result.steps, total);

  // The run's row: parameters as given and as realised, and its bookkeeping.
  const auto row =
      dump(file,
           "SELECT run_id, canonical, N, nu_requested, mu, tau, torque_given_as, seed, "
           "status, steps, sessions, record_collisions, record_samples, record_gr, "
           "finished_at IS NOT NULL, code_version <> '', host <> '', "
           "particle_steps_per_second > 0 FROM runs");
  ASSERT_EQ(row.size(), 1u);
  EXPECT_EQ(row[0], fmt::format("{}|{}|89|{:a}|{:a}|{:a}|tau_scaled|11|complete|{}|1|1|1|1|1|1|1|1",
                                spec.id(), spec.canonical(), spec.scene.nu, spec.scene.mu,
                                spec.scene.tau, total));
  EXPECT_DOUBLE_EQ(std::stod(scalar(file, "SELECT printf('%.17g', nu) FROM runs")),
                   spec.scene.realised_nu());
  EXPECT_DOUBLE_EQ(std::stod(scalar(file, "SELECT printf('%.17g', tau_scaled) FROM runs")), 2.0);

  // The summary reads back exactly.
  Store store(file);
  expect_same_summary(load_summary(store, 1), result.summary);
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM summaries"),
            std::to_string(engine::kObservableCount + 2));  // and g0, g0_fit

  // Every sample of the window, in order, with the engine's values.
  const std::uint64_t samples = spec.protocol.measure_steps / spec.protocol.sample_interval;
  EXPECT_EQ(result.samples, samples);
  EXPECT_EQ(scalar(file, "SELECT count(*), min(step), max(step) FROM samples"),
            std::to_string(samples) + "|" +
                std::to_string(spec.protocol.warmup_steps + spec.protocol.sample_interval) + "|" +
                std::to_string(total));
  EXPECT_DOUBLE_EQ(
      std::stod(scalar(file, "SELECT printf('%.17g', avg(sigma_plus)) FROM samples")),
      std::stod(scalar(
          file, "SELECT printf('%.17g', mean) FROM summaries WHERE observable = 'sigma_plus'")));

  // Every collision started in the window (after the configuration at its first step, in which
  // touching pairs are not new, up to its last), i < j, complete ones with a post state.
  EXPECT_GT(result.collisions, 100u);
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM collisions"), std::to_string(result.collisions));
  EXPECT_EQ(scalar(file, "SELECT collisions FROM run_results"), std::to_string(result.collisions));
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM collisions WHERE first_step <= " +
                             std::to_string(spec.protocol.warmup_steps) + " OR first_step > " +
                             std::to_string(total) + " OR i >= j OR last_step < first_step"),
            "0");
  EXPECT_EQ(
      scalar(file, "SELECT count(*) FROM collisions WHERE complete = 1 AND post_xi_t IS NULL"),
      "0");
  EXPECT_EQ(
      scalar(file, "SELECT count(*) FROM collisions WHERE complete = 0 AND post_xi_t IS NOT NULL"),
      "0");
  EXPECT_EQ(scalar(file, "SELECT count(*) > 0 FROM collisions WHERE interference > 0"), "1");

  // g(r) and profiles; the checkpoint left is the final state (what the run grows from).
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM pair_distribution"),
            std::to_string(result.summary.gr_g.size()));
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM profiles"),
            std::to_string(result.summary.profile.size()));
  EXPECT_EQ(scalar(file, "SELECT step, final FROM checkpoints"),
            std::to_string(result.steps) + "|1");
  EXPECT_EQ(
      scalar(file, "SELECT segment, first_step, last_step, measure_steps FROM run_segments"),
      "1|0|" + std::to_string(result.steps) + "|" + std::to_string(spec.protocol.measure_steps));
}

TEST(ExecuteRun, StoresOnlyWhatIsRecorded) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  RunSpec spec = test_support::small_spec(0.3);
  spec.record = {false, false, false};
  const RunResult result = execute_run(spec, file);
  EXPECT_EQ(result.outcome, RunOutcome::completed);
  EXPECT_EQ(result.summary.gr_samples, 0u);
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM collisions"), "0");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM samples"), "0");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM pair_distribution"), "0");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM summaries WHERE observable = 'g0'"), "0");
  EXPECT_EQ(
      scalar(file, "SELECT record_collisions, record_samples, record_gr, gr_interval FROM runs"),
      "0|0|0|0");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM summaries"),
            std::to_string(engine::kObservableCount));
}

TEST(ExecuteRun, RecordingChangesNoResult) {
  // Turning an output on must never change the trajectory: the same summary with and without
  // a store and collision recording.
  TempDir dir;
  RunSpec recorded = test_support::small_spec(0.5);
  RunSpec plain = recorded;
  plain.record.collisions = plain.record.samples = false;
  const RunResult a = execute_run(recorded, dir / "run.sqlite");
  const RunResult b = simulate(plain);
  expect_same_summary(a.summary, b.summary);
  EXPECT_EQ(a.neighbour_builds, b.neighbour_builds);
}

// Without a store a stop request (Ctrl-C in the Python module) ends the run at the next sample:
// interrupted, with the steps it ran, polled at every sample of the warm-up and the window.
TEST(ExecuteRun, SimulateWithoutAStoreStopsWhenAsked) {
  RunSpec spec = test_support::small_spec();
  spec.record = {false, false, true};
  int polls = 0;
  ExecuteOptions options;
  options.stop_requested = [&polls] { return ++polls == 3; };
  const RunResult stopped = simulate(spec, options);
  EXPECT_EQ(stopped.outcome, RunOutcome::interrupted);
  EXPECT_EQ(polls, 3);
  EXPECT_EQ(stopped.steps, 3 * spec.protocol.sample_interval);
  EXPECT_EQ(stopped.run_id, spec.id());
  options.stop_requested = [] { return false; };
  const RunResult whole = simulate(spec, options);
  EXPECT_EQ(whole.outcome, RunOutcome::completed);
  EXPECT_EQ(whole.steps, spec.protocol.total_steps());
}

TEST(ExecuteRun, RerunningACompleteRunReadsItBackAndChangesNothing) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = test_support::small_spec(0.5);
  const RunResult first = execute_run(spec, file);
  const auto before = dump(file, "SELECT * FROM runs");
  const auto results = test_support::results_of(file);
  std::vector<std::string> notices;
  ExecuteOptions options;
  options.on_notice = [&notices](const std::string& n) { notices.push_back(n); };
  const RunResult second = execute_run(spec, file, options);
  EXPECT_EQ(second.outcome, RunOutcome::already_complete);
  EXPECT_EQ(second.steps, first.steps);
  EXPECT_EQ(second.collisions, first.collisions);
  expect_same_summary(second.summary, first.summary);
  EXPECT_EQ(dump(file, "SELECT * FROM runs"), before);
  EXPECT_EQ(test_support::results_of(file), results);
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_NE(notices[0].find("already holds the complete run"), std::string::npos);
}

TEST(ExecuteRun, ResumesAfterEveryInterruptionToTheUninterruptedStore) {
  TempDir dir;
  const RunSpec spec = test_support::small_spec(1.0);
  const auto reference = dir / "reference.sqlite";
  ExecuteOptions once;  // no checkpoint at all
  once.checkpoint_seconds = 0;
  execute_run(spec, reference, once);

  const auto file = dir / "interrupted.sqlite";
  ExecuteOptions options;
  options.checkpoint_every_steps = 300;
  // Stops after 40 to 89 samples each time: in the warm-up, near the window start and inside it.
  int polls = 0, sessions = 0;
  options.stop_requested = [&] { return ++polls == 40 + (sessions * 17) % 50; };
  std::uint64_t last_step = 0;
  for (;;) {
    polls = 0;
    const RunResult r = execute_run(spec, file, options);
    ++sessions;
    if (r.outcome == RunOutcome::completed) break;
    ASSERT_EQ(r.outcome, RunOutcome::interrupted);
    EXPECT_GT(r.steps, last_step);
    EXPECT_EQ(r.resumed_from_step, last_step);
    last_step = r.steps;
    EXPECT_EQ(scalar(file, "SELECT status, steps FROM runs"),
              "interrupted|" + std::to_string(r.steps));
    EXPECT_EQ(scalar(file, "SELECT step FROM checkpoints"), std::to_string(r.steps));
    ASSERT_LT(sessions, 50);
  }
  EXPECT_GT(sessions, 5);
  EXPECT_EQ(scalar(file, "SELECT sessions FROM runs"), std::to_string(sessions));
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
}

TEST(ExecuteRun, RecordsAfterTheCheckpointAreDiscardedOnResume) {
  TempDir dir;
  const RunSpec spec = test_support::small_spec(0.6);
  const auto reference = dir / "reference.sqlite";
  execute_run(spec, reference);

  const auto file = dir / "run.sqlite";
  ASSERT_EQ(test_support::execute_until_poll(spec, file, 400).outcome, RunOutcome::interrupted);
  // Rows a writer might have left after its checkpoint: resuming must not keep them.
  test_support::raw_execute(
      file,
      "INSERT INTO collision_rows (row_key, pair, first_step, steps, pre_xi, angles, "
      "friction_overlap) SELECT max(row_key) + 1, 1, 999999, 32, 1065353216 << 32, 0, "
      "1036831949 FROM collision_rows;"
      "INSERT INTO sample_rows (run, step, time, strain, max_overlap) "
      "VALUES (1, 999999, 0, 0, 0);");
  EXPECT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
}

// The collisions a checkpoint holds open are restored before the store is open to write (the
// run's ForwardedCollisions sink): each reaches the record queue, and the store, exactly once
// after the resume, in the table of its precision, as in the run made in one go.
TEST(ExecuteRun, TheCollisionsOpenAtACheckpointAreStoredOnceAfterTheResume) {
  for (const bool in_double : {false, true}) {
    SCOPED_TRACE(in_double ? "collision_rows_double" : "collision_rows");
    TempDir dir;
    RunSpec spec = test_support::small_spec(1.0);
    spec.record.collisions_in_double = in_double;
    const auto reference = dir / "reference.sqlite";
    execute_run(spec, reference);

    const auto file = dir / "resumed.sqlite";
    // Inside the window (the warm-up is 250 samples): collisions are being tracked.
    ASSERT_EQ(test_support::execute_until_poll(spec, file, 400).outcome, RunOutcome::interrupted);
    const std::string step = scalar(file, "SELECT step FROM checkpoints");
    ASSERT_GT(std::stoull(step), spec.protocol.warmup_steps);
    const std::string open_at_checkpoint =
        "SELECT i, j, first_step, last_step, pre_xi_n, post_xi_n, max_overlap, complete FROM "
        "collisions WHERE first_step <= " +
        step + " AND last_step >= " + step + " ORDER BY collision_id";
    const std::vector<std::string> open = dump(reference, open_at_checkpoint);
    ASSERT_FALSE(open.empty()) << "no collision went on across the checkpoint at step " << step;
    EXPECT_TRUE(dump(file, open_at_checkpoint).empty())
        << "a collision still open at the checkpoint is not stored before it closes";

    ASSERT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);
    EXPECT_EQ(dump(file, open_at_checkpoint), open);
    EXPECT_EQ(scalar(file,
                     "SELECT count(*) - count(DISTINCT i || ',' || j || ',' || first_step) "
                     "FROM collisions"),
              "0")
        << "a collision is stored twice";
    const char* other = in_double ? "collision_rows" : "collision_rows_double";
    EXPECT_EQ(scalar(file, std::string("SELECT count(*) FROM ") + other), "0");
    EXPECT_EQ(dump(file, "SELECT * FROM collisions ORDER BY collision_id"),
              dump(reference, "SELECT * FROM collisions ORDER BY collision_id"));
  }
}

// Without the energy books the collisions open at a checkpoint are restored without them too
// (the ForwardedCollisions sink declines them as the record queue does): the resumed store is
// the uninterrupted one, and no collision has a work.
TEST(ExecuteRun, ARunWithoutTheEnergyBooksResumesToTheUninterruptedStore) {
  TempDir dir;
  RunSpec spec = test_support::small_spec(1.0);
  spec.record.collision_books = false;
  const auto reference = dir / "reference.sqlite";
  execute_run(spec, reference);
  const auto file = dir / "resumed.sqlite";
  ASSERT_EQ(test_support::execute_until_poll(spec, file, 400).outcome, RunOutcome::interrupted);
  ASSERT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
  EXPECT_GT(std::stoi(scalar(file, "SELECT count(*) FROM collisions")), 100);
  EXPECT_EQ(scalar(file, "SELECT count(friction_work) + count(normal_work) FROM collisions"), "0");
}

// A store of the run with the energy books (made while they were on by default) serves the run
// asked for without them: interrupted, it resumes with them to the uninterrupted store with
// them, keeps its id, and says so; complete, it is read back as it is.
TEST(ExecuteRun, AStoreWithTheEnergyBooksServesTheRunWithoutThemAndGoesOnWithThem) {
  TempDir dir;
  RunSpec booked = test_support::small_spec(1.0);
  RunSpec asked = booked;
  asked.record.collision_books = false;
  const auto reference = dir / "reference.sqlite";
  execute_run(booked, reference);
  const auto file = dir / "resumed.sqlite";
  ASSERT_EQ(test_support::execute_until_poll(booked, file, 400).outcome, RunOutcome::interrupted);
  std::vector<std::string> notices;
  ExecuteOptions options;
  options.on_notice = [&notices](const std::string& text) { notices.push_back(text); };
  const RunResult resumed = execute_run(asked, file, options);
  ASSERT_EQ(resumed.outcome, RunOutcome::completed);
  EXPECT_EQ(resumed.run_id, booked.id());
  ASSERT_FALSE(notices.empty());
  EXPECT_NE(notices.front().find("stored with its collisions' energy books"), std::string::npos)
      << notices.front();
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
  const std::string works =
      "SELECT count(*) = count(friction_work), collision_books FROM "
      "collisions, runs";
  EXPECT_EQ(scalar(file, works), "1|1");
  EXPECT_EQ(dump(file, "SELECT * FROM collisions ORDER BY collision_id"),
            dump(reference, "SELECT * FROM collisions ORDER BY collision_id"));
  EXPECT_EQ(execute_run(asked, reference).outcome, RunOutcome::already_complete);
  EXPECT_EQ(scalar(reference, works), "1|1");
}

TEST(ExecuteRun, RefusesAStoreOfAnotherRunAndNamesTheDifference) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec first = test_support::small_spec(0.3);
  execute_run(first, file);
  const auto before = test_support::results_of(file);
  RunSpec other = first;
  other.scene.mu = 0.5;
  try {
    execute_run(other, file);
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("holds another run"), std::string::npos) << message;
    EXPECT_NE(message.find("mu (stored 0.3, now 0.5)"), std::string::npos) << message;
  }
  EXPECT_EQ(test_support::results_of(file), before);
}

TEST(ExecuteRun, AnInvalidRunDoesNotCreateTheFile) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  RunSpec spec = test_support::small_spec();
  spec.scene.nu = 0.95;
  EXPECT_THROW(execute_run(spec, file), engine::SceneError);
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(ExecuteRun, WithoutAStoreCollisionsAndSamplesCannotBeRecorded) {
  RunSpec spec = test_support::small_spec(0.2);
  try {
    simulate(spec);
    FAIL() << "expected a SceneError";
  } catch (const engine::SceneError& e) {
    EXPECT_EQ(e.key(), "record");
    EXPECT_NE(std::string(e.what()).find("--db"), std::string::npos);
  }
}

TEST(ExecuteRun, AnUnstableRunIsMarkedFailedWithItsReason) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  RunSpec spec = test_support::small_spec(0.2);
  spec.protocol.overlap_limit = 1e-4;  // any real contact exceeds it
  EXPECT_THROW(execute_run(spec, file), engine::InstabilityError);
  EXPECT_EQ(scalar(file, "SELECT status FROM runs"), "failed");
  EXPECT_NE(scalar(file, "SELECT error FROM runs").find("unstable"), std::string::npos);
}

TEST(RunSpecIdentity, MeasurementOptionsArePartOfIt) {
  RunSpec a = test_support::small_spec();
  RunSpec b = a;
  b.measurement.g0_fit_width = 0.2;
  EXPECT_NE(a.id(), b.id());
  a.record.pair_distribution = b.record.pair_distribution = false;
  EXPECT_EQ(a.id(), b.id()) << "g(r) options do not matter when g(r) is off";
  b.measurement.profile_bin_width = 2.0;
  EXPECT_NE(a.id(), b.id());
}

}  // namespace
}  // namespace spinshear::schema

namespace spinshear::schema {
namespace {

// A time step at the edge of stability with a violent shear: the run is stopped as unstable,
// and nothing non-finite reaches the store — not in the samples, not in the collisions (those
// closed between the last check and the failure are dropped with the uncommitted buffer).
TEST(ExecuteRun, AnUnstableRunWritesNothingNonFinite) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  RunSpec spec = test_support::small_spec(5.0);
  spec.scene.nu = 0.7;
  spec.scene.gamma_dot = 0.03;  // unstable after about 470 steps at this Δt
  spec.scene.dt = 0.19;
  spec.protocol.warmup_steps = 0;
  spec.protocol.measure_steps = 4000;
  spec.protocol.sample_interval = 10;
  ExecuteOptions options;
  options.checkpoint_every_steps = 20;  // commit often, so rows exist before the failure
  EXPECT_THROW(execute_run(spec, file, options), engine::InstabilityError);
  EXPECT_EQ(scalar(file, "SELECT status FROM runs"), "failed");
  EXPECT_NE(scalar(file, "SELECT count(*) FROM samples"), "0")
      << "rows were committed before the failure";
  // SQLite keeps a NaN as NULL and an infinity as ±Inf: neither may be in a measured column.
  EXPECT_EQ(scalar(file,
                   "SELECT count(*) FROM samples WHERE sigma_plus IS NULL OR T_t IS NULL "
                   "OR abs(sigma_plus) > 1e300 OR abs(Phi) > 1e300 OR max_overlap IS NULL"),
            "0");
  EXPECT_EQ(scalar(file,
                   "SELECT count(*) FROM collisions WHERE abs(pre_xi_n) > 1e300 OR "
                   "abs(pre_xi_t) > 1e300 OR abs(coalesce(post_xi_t, 0)) > 1e300 OR "
                   "max_overlap > 1e300"),
            "0");
}

TEST(RunStatus, TheEnumReadsAndWritesTheTextTheStoreHolds) {
  // The texts of the CHECK constraint of runs.status (schema/sql/0001_initial.sql).
  const std::pair<RunStatus, const char*> all[] = {{RunStatus::running, "running"},
                                                   {RunStatus::interrupted, "interrupted"},
                                                   {RunStatus::failed, "failed"},
                                                   {RunStatus::complete, "complete"}};
  for (const auto& [status, text] : all) {
    EXPECT_EQ(to_string(status), text);
    EXPECT_EQ(parse_run_status(text, "run.sqlite", "r1"), status);
  }
  EXPECT_THROW(parse_run_status("done", "run.sqlite", "r1"), StoreError);
  EXPECT_THROW(parse_run_status("Complete", "run.sqlite", "r1"), StoreError);
  try {
    parse_run_status("done", "run.sqlite", "r1");
  } catch (const StoreError& e) {
    EXPECT_EQ(std::string(e.what()),
              "run.sqlite: run r1 has the status 'done' (runs.status), which is none of running, "
              "interrupted, failed, complete: the store is damaged or not written by spinshear");
  }

  TempDir dir;
  const auto file = dir / "run.sqlite";
  ExecuteOptions stop;
  stop.stop_requested = [] { return true; };
  ASSERT_EQ(execute_run(test_support::small_spec(), file, stop).outcome, RunOutcome::interrupted);
  EXPECT_EQ(scalar(file, "SELECT status FROM runs"), "interrupted");
  {
    Store store(file);
    EXPECT_EQ(stored_runs(store).front().status, RunStatus::interrupted);
  }
  execute_run(test_support::small_spec(), file);
  EXPECT_EQ(scalar(file, "SELECT status FROM runs"), "complete");
  Store store(file);
  EXPECT_TRUE(stored_runs(store).front().complete());
}

// A store of version 5 (before cpu_seconds) read without migrating it, as the read-only check
// before a resume or revisit reads it: its run is complete, with no CPU time kept.
TEST(StoredRuns, AStoreOfVersion5ReadsWithoutItsCpuSeconds) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = test_support::small_spec();
  execute_run(spec, file);
  test_support::raw_execute(file, "ALTER TABLE runs DROP COLUMN cpu_seconds");
  Store store(file, {.read_only = true, .create = false});
  const std::vector<StoredRun> runs = stored_runs(store);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_TRUE(runs.front().complete());
  EXPECT_EQ(runs.front().cpu_seconds, 0.0);
  EXPECT_EQ(runs.front().run_id, spec.id());
}

}  // namespace
}  // namespace spinshear::schema
