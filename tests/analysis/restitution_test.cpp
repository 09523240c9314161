// The theory takes the run's normal restitution e (physics.md §2, §9): runs.restitution reaches
// Lun's inputs, separates series, and sets the slope (1 + e) of Walton–Braun's curve in figure 4.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/reference_curves.hpp"
#include "spinshear/analysis/run_points.hpp"
#include "support/csv.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::analysis {
namespace {

namespace fs = std::filesystem;
using test_support::TempDir;

class Restitution : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    schema::RunSpec elastic = test_support::tiny_spec(0.5, 0.3, 1e-2, 0.0, 0.5);
    schema::RunSpec damped = elastic;
    damped.scene.restitution = 0.8;
    campaign_ = new fs::path(dir_->path() / "campaign.sqlite");
    test_support::build_campaign({elastic, damped}, dir_->path(), *campaign_);
  }
  static void TearDownTestSuite() {
    delete campaign_;
    delete dir_;
  }
  static TempDir* dir_;
  static fs::path* campaign_;
};
TempDir* Restitution::dir_ = nullptr;
fs::path* Restitution::campaign_ = nullptr;

TEST_F(Restitution, ReachesLunInputsAndSeparatesSeries) {
  const Campaign campaign = load_campaign({*campaign_});
  ASSERT_EQ(campaign.runs.size(), 2u);
  const auto points = group_replicas(campaign.runs);
  ASSERT_EQ(points.size(), 2u);           // same (ν, μ, γ̇, τ̃, box, Δt): only e differs
  EXPECT_EQ(points[0].restitution, 0.8);  // sorted by e within (ν, μ)
  EXPECT_EQ(points[1].restitution, 1.0);
  const auto series = group_series(points);
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].restitution, 0.8);
  EXPECT_EQ(series[1].restitution, 1.0);
  for (const Series& s : series) {
    ASSERT_EQ(s.points.size(), 1u);
    EXPECT_EQ(s.points[0]->restitution, s.restitution);
  }
  std::string why;
  const auto damped = lun_inputs(points[0], 0.1, &why);
  ASSERT_TRUE(damped) << why;
  EXPECT_EQ(damped->e, 0.8);
  const auto elastic = lun_inputs(points[1], 0.1, &why);
  ASSERT_TRUE(elastic) << why;
  EXPECT_EQ(elastic->e, 1.0);
}

TEST_F(Restitution, WaltonBraunCurveOfFigure4HasTheSlopeOnePlusE) {
  const Campaign campaign = load_campaign({*campaign_});
  const Study study = make_study(campaign);
  const Figure f = figure4(study);
  ASSERT_TRUE(f.skipped.empty()) << f.skipped;
  ASSERT_EQ(f.tables.size(), 2u);
  const Table& ref = f.tables[1];
  ASSERT_TRUE(ref.has_column("restitution"));
  const double mu = 0.3, K = 0.5;
  std::size_t checked[2] = {0, 0};
  for (std::size_t r = 0; r < ref.rows().size(); ++r) {
    const double e = ref.number(r, "restitution");
    ASSERT_TRUE(e == 0.8 || e == 1.0) << e;
    const double theta = ref.number(r, "theta");
    const WaltonBraunModel wb{mu, e, 0.0, K};
    if (theta <= walton_braun_sticking_angle(wb)) continue;
    // Sliding collisions: β = −1 + (1 + 1/K) μ (1 + e) cot ϑ (physics.md §8).
    EXPECT_NEAR(ref.number(r, "beta_walton_braun"),
                -1.0 + (1.0 + 1.0 / K) * mu * (1.0 + e) / std::tan(theta), 1e-12)
        << "theta " << theta << " e " << e;
    ++checked[e == 0.8 ? 0 : 1];
  }
  EXPECT_GT(checked[0], 10u);
  EXPECT_GT(checked[1], 10u);
  // The per-bin table names each series' e and uses it for its curve.
  const Table& bins = f.tables[0];
  ASSERT_TRUE(bins.has_column("restitution"));
  for (std::size_t r = 0; r < bins.rows().size(); ++r) {
    const WaltonBraunModel wb{mu, bins.number(r, "restitution"), 0.0, K};
    EXPECT_DOUBLE_EQ(bins.number(r, "beta_walton_braun"),
                     walton_braun_roughness(bins.number(r, "theta"), wb));
  }
  // The runs table carries e, since one run is damped.
  const Table runs = runs_table(study);
  ASSERT_TRUE(runs.has_column("restitution"));
}

TEST_F(Restitution, TheStudyFindsTheSeriesOfItsOwnE) {
  const Campaign campaign = load_campaign({*campaign_});
  const Study study = make_study(campaign);
  ASSERT_EQ(study.analyses.size(), 2u);  // (0.5, 0.3) at e = 0.8 first, then at e = 1
  const auto both = study.series_with({{"nu_requested", 0.5}, {"mu", 0.3}});
  ASSERT_EQ(both.size(), 2u);  // (ν, μ) alone does not name a series: e differs
  const auto elastic = study.series_with({{"nu_requested", 0.5}, {"restitution", 1.0}});
  ASSERT_EQ(elastic.size(), 1u);
  EXPECT_EQ(elastic[0]->restitution, 1.0);
  const auto damped = study.series_with({{"nu_requested", 0.5}, {"restitution", 0.8}});
  ASSERT_EQ(damped.size(), 1u);
  EXPECT_EQ(damped[0]->restitution, 0.8);
  EXPECT_TRUE(study.series_with({{"restitution", 0.9}}).empty());
  EXPECT_TRUE(study.series_with({{"nu_requested", 0.6}}).empty());
  // Every name of a series says its e, the elastic one too: e is what differs.
  EXPECT_EQ(study.named, (std::vector<std::string>{"restitution"}));
  EXPECT_EQ(series_name(*damped[0], true), "ν = 0.5, μ = 0.3, e = 0.8");
  EXPECT_EQ(series_name(*elastic[0], false), "nu = 0.5, mu = 0.3, e = 1");
}

TEST_F(Restitution, UndampedDataKeepsItsTablesWithoutTheColumn) {
  LoadOptions only_elastic;
  only_elastic.runs_where = "restitution = 1.0";
  const Campaign campaign = load_campaign({*campaign_}, only_elastic);
  ASSERT_EQ(campaign.runs.size(), 1u);
  const Study study = make_study(campaign);
  EXPECT_TRUE(study.named.empty());
  EXPECT_EQ(series_name(study.analyses.at(0), false), "nu = 0.5, mu = 0.3");
  // The runs table lists every parameter of the state; the figures' keys only what differs.
  EXPECT_TRUE(runs_table(study).has_column("restitution"));
  const Figure f = figure4(study);
  ASSERT_EQ(f.tables.size(), 2u);
  EXPECT_FALSE(f.tables[0].has_column("restitution"));
  EXPECT_FALSE(f.tables[1].has_column("restitution"));
}

TEST_F(Restitution, AStoreWithoutTheColumnReadsAsUndamped) {
  // A store of an older schema opened for reading is not migrated: its runs are undamped.
  const fs::path old_store = dir_->path() / "older.sqlite";
  fs::copy_file(dir_->path() / "run-0.sqlite", old_store);
  {
    schema::Store store(old_store);
    store.execute("ALTER TABLE runs DROP COLUMN restitution");
  }
  const Campaign campaign = load_campaign({old_store});
  ASSERT_EQ(campaign.runs.size(), 1u);
  EXPECT_EQ(campaign.runs[0].restitution, 1.0);
}

}  // namespace
}  // namespace spinshear::analysis
