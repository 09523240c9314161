// A study that mixes tangential laws: the Coulomb runs have no κ_t/κ_n (NaN in the store), and
// their series still finds its rows in every table, with a legend that leaves κ_t/κ_n out.
#include <gtest/gtest.h>

#include <cmath>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::analysis {
namespace {

namespace fs = std::filesystem;
using test_support::TempDir;

TEST(ContactLawSeries, CoulombAndSpringRunsEachKeepTheirRowsAndLegend) {
  TempDir dir;
  schema::RunSpec coulomb = test_support::tiny_spec(0.5, 0.3, 1e-2, 0.0, 0.5);
  schema::RunSpec spring = coulomb;
  spring.scene.tangential = "spring";
  const fs::path campaign_file = dir.path() / "campaign.sqlite";
  test_support::build_campaign({coulomb, spring}, dir.path(), campaign_file);
  const Study study = make_study(load_campaign({campaign_file}));
  ASSERT_EQ(study.analyses.size(), 2u);
  const Figure f = figure4(study);
  ASSERT_TRUE(f.skipped.empty()) << f.skipped;
  ASSERT_TRUE(f.plot);
  std::vector<std::string> labels;
  for (const PlotPanel& panel : f.plot->panels) {
    for (const PlotCurve& curve : panel.curves) {
      if (curve.title.rfind("ν = ", 0) != 0) continue;  // a series, not a theory's line
      EXPECT_FALSE(curve.points.empty()) << panel.title << ": " << curve.title << " has no point";
      labels.push_back(curve.title);
    }
  }
  ASSERT_FALSE(labels.empty());
  bool saw_coulomb = false, saw_spring = false;
  for (const std::string& label : labels) {
    EXPECT_EQ(label.find("nan"), std::string::npos) << label;
    saw_coulomb = saw_coulomb || label.find("coulomb") != std::string::npos;
    saw_spring = saw_spring || label.find("spring") != std::string::npos;
  }
  EXPECT_TRUE(saw_coulomb);
  EXPECT_TRUE(saw_spring);
}

}  // namespace
}  // namespace spinshear::analysis
