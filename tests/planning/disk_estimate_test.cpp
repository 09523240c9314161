// The disk and merge estimates of `spinshear plan` and the ETA: the merge's pace as the database
// grows, and the collision rates measured for the campaign's states.
#include "spinshear/planning/disk_estimate.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "spinshear/planning/collision_rates.hpp"
#include "support/campaigns.hpp"

namespace spinshear::planning {
namespace {

TEST(MergeEstimate, ThePaceIsLinearInSecondsPerByteBetweenTheMeasuredPointsAndFlatBeyond) {
  const auto& p = kMergePace;
  ASSERT_GE(p.size(), 2u);
  EXPECT_DOUBLE_EQ(merge_seconds_per_byte(0.0), 1.0 / p[0].bytes_per_second);
  EXPECT_DOUBLE_EQ(merge_seconds_per_byte(-1.0), 1.0 / p[0].bytes_per_second);
  const double middle = 0.5 * (p[0].database_bytes + p[1].database_bytes);
  EXPECT_DOUBLE_EQ(merge_seconds_per_byte(middle),
                   0.5 / p[0].bytes_per_second + 0.5 / p[1].bytes_per_second);
  EXPECT_DOUBLE_EQ(merge_seconds_per_byte(p[1].database_bytes), 1.0 / p[1].bytes_per_second);
  EXPECT_DOUBLE_EQ(merge_seconds_per_byte(10.0 * p.back().database_bytes),
                   1.0 / p.back().bytes_per_second);
  for (std::size_t k = 0; k + 1 < p.size(); ++k)  // the points are in order of size
    EXPECT_LT(p[k].database_bytes, p[k + 1].database_bytes);
}

TEST(MergeEstimate, ItsSecondsAreThePaceIntegratedOverTheSizesTheDatabasePasses) {
  const auto& p = kMergePace;
  auto pace = [](double bytes) { return merge_seconds_per_byte(bytes); };
  // Small stores into an empty database: their bytes at the first pace, and each store's cost.
  EXPECT_NEAR(merge_seconds(1e6, 0), 1e6 * 0.5 * (pace(0) + pace(1e6)), 1e-12);
  EXPECT_NEAR(merge_seconds(1e6, 8), 8 * kMergeSecondsPerStore + merge_seconds(1e6, 0), 1e-12);
  EXPECT_DOUBLE_EQ(merge_seconds(0.0, 8), 8 * kMergeSecondsPerStore);
  // Across a measured point, by hand: two trapezoids meeting at it.
  const double a = p[1].database_bytes - 1e9, b = p[1].database_bytes + 1e9;
  const double by_hand = 0.5 * 1e9 * (pace(a) + 1.0 / p[1].bytes_per_second) +
                         0.5 * 1e9 * (1.0 / p[1].bytes_per_second + pace(b));
  EXPECT_NEAR(merge_seconds(2e9, 0, a), by_hand, 1e-9 * by_hand);
  // Merging A, then B into the grown database, is merging A and B at once.
  EXPECT_NEAR(merge_seconds(5e9, 0, 1e9), merge_seconds(2e9, 0, 1e9) + merge_seconds(3e9, 0, 3e9),
              1e-9 * merge_seconds(5e9, 0, 1e9));
  // The same bytes take no less time into a fuller database (the same, to rounding, at one pace).
  EXPECT_GE(merge_seconds(1e9, 0, 10e9), merge_seconds(1e9, 0, 0.0) * (1.0 - 1e-12));
  // The table gives back the merges it was fitted to (docs/campaigns.md): the sixth fast study's
  // 120 stores, a 16.7 GB database, in 3 min 56 s; the demo's 8, 67.9 MB, in 1.06 s.
  EXPECT_NEAR(merge_seconds(16.69e9, 120), 236.1, 1.0);
  EXPECT_NEAR(merge_seconds(67.9e6, 8), 1.06, 0.02);
}

TEST(MergeEstimate, ACampaignsMergeIsItsRunsMergedBytesAtThePaceOfTheDatabaseItGrows) {
  const runner::Campaign c = test_support::parse(test_support::campaign_text(
      "m", 2.0, "[grid]\nnu = [0.3, 0.7]\nmu = [0.3]\ngamma_dot = [1e-2]\n"));
  std::vector<const runner::PlannedRun*> runs;
  double bytes = 0;
  for (const runner::PlannedRun& run : c.runs) {
    runs.push_back(&run);
    bytes += estimate_disk(run).merged_bytes;
  }
  ASSERT_GT(bytes, 0.0);
  EXPECT_DOUBLE_EQ(estimate_merge_seconds(runs), merge_seconds(bytes, 2));
  EXPECT_DOUBLE_EQ(estimate_merge_seconds(runs, 5e9), merge_seconds(bytes, 2, 5e9));
}

// A run without the collisions' energy books (the default) stores each collision in four bytes
// less; in double precision its works are NULL either way.
TEST(DiskEstimate, ARunWithoutTheEnergyBooksTakesFourBytesLessACollision) {
  const runner::Campaign c = test_support::parse(test_support::campaign_text(
      "b", 2.0, "[grid]\nnu = [0.7]\nmu = [0.3]\ngamma_dot = [1e-2]\n"));
  ASSERT_EQ(c.runs.size(), 1u);
  runner::PlannedRun without = c.runs[0];
  ASSERT_FALSE(without.spec.record.collision_books);
  runner::PlannedRun with = without;
  with.spec.record.collision_books = true;
  const DiskEstimate a = estimate_disk(with), b = estimate_disk(without);
  ASSERT_GT(a.collisions, 0.0);
  EXPECT_DOUBLE_EQ(b.collisions, a.collisions);
  EXPECT_NEAR(a.run_store_bytes - b.run_store_bytes, kUnbookedBytesSaved * a.collisions,
              1e-9 * a.run_store_bytes);
  EXPECT_NEAR(a.merged_bytes - b.merged_bytes, kUnbookedBytesSaved * a.collisions,
              1e-9 * a.merged_bytes);
  with.spec.record.collisions_in_double = without.spec.record.collisions_in_double = true;
  EXPECT_DOUBLE_EQ(estimate_disk(with).run_store_bytes, estimate_disk(without).run_store_bytes);
}

// A state (ν, μ, e, γ̇, Δt, ...) is measured at its smallest and largest torque, and a run between
// them gets the rate linear in τ̃; two restitutions are two states. Runs that record no
// collisions are not measured.
TEST(CollisionRates, EachStateIsMeasuredAtItsTorquesEndsAndARunBetweenIsLinearInTheTorque) {
  const runner::Campaign c = test_support::parse(R"(
[campaign]
seed = 3
[scene]
box = 30.0
dt = 0.01
warmup_strain = 1.0
measure_strain = 2.0
record = { collisions = true, samples = false, gr = false }
[[grid]]
name = "sheared"
nu = [0.7]
mu = [0.3]
gamma_dot = [1e-2]
tau_scaled = [0.0, 5.0, 10.0]
restitution = [0.9, 1.0]
[[grid]]
name = "unrecorded"
nu = [0.5]
mu = [0.3]
gamma_dot = [1e-2]
[[override]]
where = { grid = "unrecorded" }
set = { record = { collisions = false } }
)");
  const CollisionCalibration calibration{
      .warmup_strain = 0.5, .dilute_warmup = 0.0, .window_strain = 0.5};
  const CollisionRates rates = measure_collision_rates(c, calibration);
  ASSERT_EQ(rates.measurements().size(), 4u);  // e = 0.9 and 1, each at tau_scaled = 0 and 10
  for (const CollisionRateMeasurement& m : rates.measurements()) {
    EXPECT_GT(m.collisions, 100u);
    EXPECT_DOUBLE_EQ(
        m.per_disk_per_strain,
        static_cast<double>(m.collisions) / (static_cast<double>(m.particles) * m.window_strain));
    EXPECT_NEAR(m.window_strain, 0.5, 1e-9);
    EXPECT_EQ(m.box, 30.0);  // the run's own box: smaller than the calibration's cap
  }
  std::size_t covered = 0;
  for (const runner::PlannedRun& run : c.runs) {
    if (run.grid == "unrecorded") {
      EXPECT_FALSE(rates.covers(run));
      continue;
    }
    ASSERT_TRUE(rates.covers(run));
    ++covered;
    const double e = run.spec.scene.restitution;
    double at_zero = 0, at_ten = 0;
    for (const CollisionRateMeasurement& m : rates.measurements())
      if (m.restitution == e) (m.tau_scaled == 0.0 ? at_zero : at_ten) = m.per_disk_per_strain;
    const double ts = run.spec.tau_scaled();
    EXPECT_NEAR(rates.per_disk_per_strain(run), at_zero + ts / 10.0 * (at_ten - at_zero),
                1e-9 * at_zero)
        << ts;
    // The disk estimate counts that rate over the run's window.
    const double strain = static_cast<double>(run.spec.protocol.measure_steps) * run.spec.scene.dt *
                          run.spec.scene.gamma_dot;
    EXPECT_NEAR(estimate_disk(run, &rates).collisions,
                rates.per_disk_per_strain(run) * static_cast<double>(run.particle_count()) * strain,
                1e-6);
  }
  EXPECT_EQ(covered, 6u);
  EXPECT_NE(collision_state_key(c.runs[0]), collision_state_key(c.runs[3]));  // e = 0.9 and 1
}

}  // namespace
}  // namespace spinshear::planning
