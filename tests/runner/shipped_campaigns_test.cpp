// Every campaign file shipped in campaigns/ parses and validates, and the ready campaigns hold
// what docs/campaigns.md says they hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "support/campaigns.hpp"

namespace spinshear::runner {
namespace {

namespace fs = std::filesystem;
const fs::path kCampaigns = SPINSHEAR_CAMPAIGNS_DIR;

TEST(ShippedCampaigns, EveryFileParsesAndValidates) {
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(kCampaigns)) {
    if (entry.path().extension() != ".toml") continue;
    // accuracy-model.toml is the measured accuracy model plan --tolerance reads, not a campaign
    // (the analysis suite reads it: AccuracyModel.TheShippedModelCoversTheHardStates).
    if (entry.path().filename() == "accuracy-model.toml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    try {
      const Campaign c = load_campaign(entry.path());
      EXPECT_FALSE(c.runs.empty());
      EXPECT_FALSE(c.description.empty());
      EXPECT_EQ(test_support::ids_of(c).size(), c.runs.size());
      for (const auto& run : c.runs) EXPECT_NO_THROW(schema::validate(run.spec));
    } catch (const CampaignError& e) {
      ADD_FAILURE() << e.what();
    }
  }
  EXPECT_GE(files, 3u);
}

// Every scene parameter became a grid axis and a where key; the shipped campaigns' runs kept
// their ids and their order (the ids as the build before that change listed them). Since the
// collisions' energy books are off by default, a run that records collisions has another id,
// and the folder of the id it had, with the books, serves it (adopt_stored_runs): so the list
// holds the ids of the runs with the books.
TEST(ShippedCampaigns, RunsKeepTheirIdsAndOrder) {
  std::ifstream in(SPINSHEAR_CAMPAIGN_IDS);
  ASSERT_TRUE(in) << SPINSHEAR_CAMPAIGN_IDS;
  std::map<std::string, std::vector<std::string>> expected;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string file, id;
    fields >> file >> id;
    expected[file].push_back(id);
  }
  ASSERT_GE(expected.size(), 8u);
  for (const auto& [file, ids] : expected) {
    SCOPED_TRACE(file);
    const Campaign c = load_campaign(kCampaigns / file);
    std::vector<std::string> now;
    for (const auto& run : c.runs) now.push_back(run.spec.booked().value_or(run.spec).id());
    EXPECT_EQ(now, ids);
  }
}

TEST(ShippedCampaigns, DemoIsAboutEightSmallRuns) {
  const Campaign c = load_campaign(kCampaigns / "demo.toml");
  EXPECT_EQ(c.runs.size(), 8u);
  std::set<double> nu, mu, tau;
  for (const auto& run : c.runs) {
    nu.insert(run.spec.scene.nu);
    mu.insert(run.spec.scene.mu);
    tau.insert(run.spec.scene.tau);
    EXPECT_LE(run.particle_count(), 400u);
    EXPECT_LT(run.particle_steps(), 2e8);
    EXPECT_TRUE(run.spec.record.collisions);
    EXPECT_TRUE(run.spec.record.samples);
  }
  EXPECT_EQ(nu, (std::set<double>{0.3, 0.7}));
  EXPECT_EQ(mu, (std::set<double>{0.3, 0.8}));
  EXPECT_EQ(tau.size(), 2u);
  EXPECT_EQ(tau.count(0.0), 1u);
}

TEST(ShippedCampaigns, Paper2011CoversTheStudyOfPhysicsSection11) {
  const Campaign c = load_campaign(kCampaigns / "paper-2011.toml");
  std::set<double> nu;
  std::map<std::pair<double, double>, double> largest_tau_scaled;
  for (const auto& run : c.runs) {
    const auto& s = run.spec.scene;
    nu.insert(s.nu);
    // Boxes of the study: 600a at ν = 0.1, 200a elsewhere.
    EXPECT_EQ(s.box, s.nu == 0.1 ? 600.0 : 200.0) << "nu = " << s.nu;
    EXPECT_EQ(s.dt, 0.01);
    auto& m = largest_tau_scaled[{s.nu, s.mu}];
    m = std::max(m, run.spec.tau_scaled());
  }
  for (double v : {0.1, 0.3, 0.5, 0.7, 0.8}) EXPECT_EQ(nu.count(v), 1u) << v;
  EXPECT_GE(nu.size(), 15u) << "the g0 sweep";
  // Torque sweeps at every (ν, μ) of figures 4-8.
  for (double v : {0.1, 0.3, 0.5, 0.7, 0.8})
    for (double m : {0.3, 0.8}) EXPECT_GT((largest_tau_scaled[{v, m}]), 0.0) << v << " " << m;
  // The frictionless g0 sweep for the low-density line of figure 2.
  EXPECT_TRUE(std::any_of(c.runs.begin(), c.runs.end(),
                          [](const PlannedRun& r) { return r.spec.scene.mu == 0.0; }));
}

TEST(ShippedCampaigns, BagnoldIsTheShearRateCollapseAndSharesItsRunsWithTheStudy) {
  const Campaign bagnold = load_campaign(kCampaigns / "bagnold.toml");
  const Campaign paper = load_campaign(kCampaigns / "paper-2011.toml");
  std::set<double> gamma_dot;
  for (const auto& run : bagnold.runs) {
    EXPECT_EQ(run.spec.scene.nu, 0.7);
    EXPECT_EQ(run.spec.scene.mu, 0.3);
    gamma_dot.insert(run.spec.scene.gamma_dot);
  }
  EXPECT_EQ(gamma_dot, (std::set<double>{0.5e-3, 1e-3, 2e-3}));
  const auto paper_ids = test_support::ids_of(paper);
  for (const auto& run : bagnold.runs)
    EXPECT_EQ(paper_ids.count(run.id()), 1u)
        << "figure 1's run " << run.id() << " is not the study's: it would be run twice";
}

}  // namespace
}  // namespace spinshear::runner
