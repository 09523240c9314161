// The accuracy-versus-cost report on a small real campaign that varies Δt and the friction rule
// around a baseline: series, references, relative errors, recommendations, and the CLI.
#include "spinshear/planning/cost_report.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/csv.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::analysis {
namespace {

using namespace planning;

using test_support::TempDir;

class CostReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new TempDir();
    std::vector<schema::RunSpec> specs;
    schema::RunSpec baseline = test_support::tiny_spec(0.6, 0.3, 1e-2, 2.0, 1.0);
    specs.push_back(baseline);           // dt = 0.01, capped
    schema::RunSpec replica = baseline;  // its second replica: the same setting, another seed
    replica.replica = 1;
    replica.scene.seed = 8;
    specs.push_back(replica);
    schema::RunSpec fine = baseline;
    fine.scene.dt = 0.005;
    fine.protocol.warmup_steps *= 2;
    fine.protocol.measure_steps *= 2;
    specs.push_back(fine);
    schema::RunSpec coarse = baseline;
    coarse.scene.dt = 0.02;
    coarse.protocol.warmup_steps /= 2;
    coarse.protocol.measure_steps /= 2;
    specs.push_back(coarse);
    schema::RunSpec sign = baseline;
    sign.scene.friction = engine::FrictionRule::sign;
    specs.push_back(sign);
    test_support::build_campaign(specs, folder_->path(), *folder_ / "campaign.sqlite");
  }
  static void TearDownTestSuite() { delete folder_; }
  static TempDir* folder_;
};
TempDir* CostReportTest::folder_ = nullptr;

TEST_F(CostReportTest, SortsRunsIntoKnobSeriesAgainstTheirMostAccurateSetting) {
  const Campaign campaign = load_campaign({*folder_ / "campaign.sqlite"});
  ASSERT_EQ(campaign.runs.size(), 5u);
  const CostReport report = cost_report(campaign);
  ASSERT_EQ(report.series.size(), 2u);  // dt and friction vary; box, window, sampling do not
  const CostSeries* dt = nullptr;
  const CostSeries* friction = nullptr;
  for (const auto& s : report.series) {
    if (s.knob == Knob::time_step) dt = &s;
    if (s.knob == Knob::friction) friction = &s;
  }
  ASSERT_NE(dt, nullptr);
  ASSERT_NE(friction, nullptr);
  ASSERT_EQ(dt->points.size(), 3u);
  EXPECT_DOUBLE_EQ(dt->points.back().value, 0.005);  // the reference: the smallest Δt
  EXPECT_TRUE(dt->points.back().reference);
  EXPECT_DOUBLE_EQ(dt->points.front().value, 0.02);
  ASSERT_EQ(friction->points.size(), 2u);
  EXPECT_EQ(friction->points.back().value_text, "capped");

  for (const auto& s : report.series)
    for (const CostPoint& p : s.points) {
      // The baseline (dt = 0.01, capped) has two replicas, the other settings one.
      const bool baseline = p.run->dt == 0.01 && p.run->friction_rule == "capped";
      ASSERT_EQ(p.runs.size(), baseline ? 2u : 1u);
      const auto& plus = p[Quantity::sigma_plus];
      ASSERT_TRUE(plus.deviation.available());
      const CostPoint& ref = s.points.back();
      if (p.reference) {
        EXPECT_EQ(plus.deviation.mean, 0.0);
      } else {
        // By hand: (x − x_ref) / |x_ref| from the stored Bagnold values, signed.
        const double expected = (plus.value.mean - ref[Quantity::sigma_plus].value.mean) /
                                std::abs(ref[Quantity::sigma_plus].value.mean);
        EXPECT_DOUBLE_EQ(plus.deviation.mean, expected);
        EXPECT_GT(plus.deviation.error, 0.0);
      }
      // The replicas' standard deviation, relative to the reference; none from a single run.
      if (baseline) {
        const double a = p.runs[0]->bagnold("sigma_plus").mean;
        const double b = p.runs[1]->bagnold("sigma_plus").mean;
        EXPECT_NEAR(
            plus.spread,
            std::abs(a - b) / std::sqrt(2.0) / std::abs(ref[Quantity::sigma_plus].value.mean),
            1e-12);
        EXPECT_DOUBLE_EQ(plus.value.mean, 0.5 * (a + b));
      } else {
        EXPECT_TRUE(std::isnan(plus.spread));
      }
      EXPECT_GT(p.wall_seconds, 0.0);
      EXPECT_GT(p.cpu_seconds, 0.0);  // stored by the run (getrusage)
      EXPECT_LE(p.cpu_seconds, 2.0 * p.wall_seconds + 0.05);
      EXPECT_GT(p.particle_steps, 0.0);
      EXPECT_TRUE(p.energy_balance.available());
      EXPECT_TRUE(p[Quantity::g0].value.available());
      EXPECT_TRUE(p[Quantity::beta_eff].value.available());
    }
  // β_eff has no block error: the dt series' reference (Δt = 0.005) is one run, so β_eff has
  // no noise estimate there and no deviation of it is judged; σ̃_+ has its block error.
  EXPECT_FALSE(dt->compared[static_cast<std::size_t>(Quantity::beta_eff)]);
  EXPECT_TRUE(dt->compared[static_cast<std::size_t>(Quantity::sigma_plus)]);
  // The particle-steps double when Δt halves over the same strain.
  EXPECT_NEAR(dt->points[2].particle_steps / dt->points[1].particle_steps, 2.0, 1e-9);
  // Every recommendation names a choice within its tolerance, or none.
  ASSERT_EQ(report.recommendations.size(), 2u);
  for (const auto& r : report.recommendations)
    if (r.choice != nullptr) {
      for (const auto& s : report.series)
        if (s.knob == r.knob) {
          EXPECT_TRUE(within(*r.choice, s, r.tolerance));
        }
    }
  const std::string markdown = cost_markdown(report, "test machine");
  EXPECT_NE(markdown.find("### Within the tolerance, per knob"), std::string::npos);
  EXPECT_NE(markdown.find("test machine"), std::string::npos);
  EXPECT_EQ(markdown.find("nan"), std::string::npos);
}

TEST_F(CostReportTest, CommandWritesTheTableAndTheMarkdown) {
  const auto out = *folder_ / "report";
  const auto md = *folder_ / "accuracy.md";
  const auto r =
      test_support::run_spinshear({"report", "cost", (*folder_ / "campaign.sqlite").string(),
                                   "--out", out.string(), "--markdown", md.string(), "--plot"},
                                  folder_->path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Within the tolerance"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "cost.csv"));
  EXPECT_TRUE(std::filesystem::exists(md));
  EXPECT_TRUE(std::filesystem::exists(out / "cost_error_vs_seconds.png")) << r.err;
  const auto table = test_support::read_csv(out / "cost.csv");
  EXPECT_EQ(table.rows.size(), 5u);  // 3 dt points + 2 friction points (the baseline in both)
}

TEST(CostReport, ACampaignWithoutKnobSeriesIsAClearError) {
  TempDir folder;
  test_support::build_campaign({test_support::tiny_spec(0.5, 0.3, 1e-2, 0.0, 0.5)}, folder.path(),
                               folder / "c.sqlite");
  const Campaign campaign = load_campaign({folder / "c.sqlite"});
  try {
    cost_report(campaign);
    FAIL() << "one run has nothing to compare";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("accuracy.toml"), std::string::npos);
  }
}

}  // namespace
}  // namespace spinshear::analysis
