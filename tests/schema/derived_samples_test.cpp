// The samples of schema version 13 (docs/schema.md, `samples`): the view computes 13 columns
// from the 23 that sample_rows keeps, and shows the engine's own values, to the bit, at states
// that give each of them a value of its own (a torque, a dashpot, a spring, dense disks).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "spinshear/engine/protocol.hpp"
#include "spinshear/schema/run_store.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using engine::Observable;
using test_support::TempDir;

// The engine's samples of `spec`'s protocol, taken in memory.
std::vector<engine::Sample> engine_samples(const RunSpec& spec) {
  engine::Simulation sim(spec.scene);
  engine::Measurement measurement(sim);
  engine::RunHooks hooks;
  std::vector<engine::Sample> samples;
  hooks.on_sample = [&samples](const engine::Sample& s) { samples.push_back(s); };
  while (!engine::run_protocol(sim, measurement, spec.protocol, hooks)) {
  }
  return samples;
}

// Equal values (NULL only for NaN); SQLite keeps no sign of zero, so -0 shows as 0.
bool same(Statement& s, int column, double value) {
  if (s.is_null(column)) return std::isnan(value);
  return s.column_double(column) == value;
}

void expect_view_shows_the_engine_values(const RunSpec& spec) {
  const std::vector<engine::Sample> samples = engine_samples(spec);
  ASSERT_GT(samples.size(), 10u);
  TempDir dir;
  Store store(dir / "run.sqlite");
  {
    RunWriter writer(store, runner::run_row(spec));
    RecordBuffer buffer;
    for (const engine::Sample& s : samples) buffer.add(s);
    writer.commit_checkpoint(buffer, {0}, Progress{.steps = samples.back().step});
  }
  std::string columns = "step, time, strain, max_overlap";
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    columns += ", ";
    columns += engine::name(static_cast<Observable>(k));
  }
  Statement view = store.prepare("SELECT " + columns + " FROM samples ORDER BY step");
  for (const engine::Sample& s : samples) {
    SCOPED_TRACE(s.step);
    ASSERT_TRUE(view.step());
    EXPECT_EQ(view.column_int(0), static_cast<std::int64_t>(s.step));
    EXPECT_TRUE(same(view, 1, s.time) && same(view, 2, s.strain) && same(view, 3, s.max_overlap));
    for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
      const auto o = static_cast<Observable>(k);
      EXPECT_TRUE(same(view, static_cast<int>(4 + k), s[o]))
          << engine::name(o) << ": view " << view.column_double(static_cast<int>(4 + k))
          << ", engine " << s[o];
    }
  }
  EXPECT_FALSE(view.step());
  // 13 observables are the view's alone: columns of samples and not of sample_rows.
  std::size_t derived = 0;
  for (std::size_t k = 0; k < engine::kObservableCount; ++k) {
    Statement stored =
        store.prepare("SELECT 1 FROM pragma_table_info('sample_rows') WHERE name = ?");
    stored.bind(1, engine::name(static_cast<Observable>(k)));
    derived += stored.step() ? 0 : 1;
  }
  EXPECT_EQ(derived, 13u);
  // The table keeps the others and the key: 23 columns where version 12 had 36.
  EXPECT_EQ(store.count("SELECT 1 FROM pragma_table_info('sample_rows')"), 23);
  EXPECT_EQ(store.count("SELECT 1 FROM pragma_table_info('samples')"), 36);
}

TEST(DerivedSamples, TheViewShowsTheEngineValuesInADiluteGasWithATorque) {
  RunSpec spec = test_support::small_run(0.3, 0.5, 1e-2, 5, 0.6);
  spec.scene.tau = 6.0 * 1e-4;  // τ̃/γ̇² = 6: σ_− and R of their own
  spec.record = {false, true, false};
  expect_view_shows_the_engine_values(spec);
}

TEST(DerivedSamples, TheViewShowsTheEngineValuesOfDenseDisksWithADashpotAndASpring) {
  RunSpec spec = test_support::small_run(0.8, 0.3, 1e-2, 9, 0.6);
  spec.scene.restitution = 0.9;  // D_n > 0: the energy balance has three terms
  spec.scene.tangential = "spring";
  spec.scene.tau = 2e-4;
  spec.record = {false, true, false};
  expect_view_shows_the_engine_values(spec);
}

// `WHERE run = ... AND step > ...` through the view still seeks the table's key.
TEST(DerivedSamples, ARunsSamplesAreFoundByTheKey) {
  TempDir dir;
  Store store(dir / "s.sqlite");
  Statement plan =
      store.prepare("EXPLAIN QUERY PLAN SELECT Phi FROM samples WHERE run = 1 AND step > 1000");
  std::string steps;
  while (plan.step()) steps += plan.column_text(3) + "\n";
  EXPECT_NE(steps.find("SEARCH s USING PRIMARY KEY (run=? AND step>?)"), std::string::npos)
      << steps;
}

}  // namespace
}  // namespace spinshear::schema
