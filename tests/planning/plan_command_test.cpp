// spinshear plan end to end: what a user types and sees.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "spinshear/runner/campaign_dir.hpp"
#include "support/campaigns.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

namespace fs = std::filesystem;
using test_support::campaign_text;
using test_support::contains;
using test_support::scalar;
using test_support::TempDir;

using test_support::ProcessResult;
using test_support::spinshear;

const std::string kDemo = std::string(SPINSHEAR_CAMPAIGNS_DIR) + "/demo.toml";

TEST(PlanCommand, ListsEveryRunOfTheDemoAndTheTotals) {
  const Campaign demo = load_campaign(kDemo);
  const ProcessResult r = spinshear("plan " + kDemo + " --calibration-seconds 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  for (const auto& planned : demo.runs)
    EXPECT_TRUE(contains(r.all(), planned.id())) << planned.id();
  EXPECT_TRUE(contains(r.all(), "campaign demo")) << r.all();
  EXPECT_TRUE(contains(r.all(), "total                       8")) << r.all();
  EXPECT_TRUE(contains(r.all(), "est. core-hours")) << r.all();
  EXPECT_TRUE(contains(r.all(), "cost is an estimate")) << r.all();
  EXPECT_TRUE(contains(r.all(), "particle-steps/s")) << r.all();
}

TEST(PlanCommand, JsonHasEveryRunWithItsCostAndTheTotals) {
  const Campaign demo = load_campaign(kDemo);
  const ProcessResult r = spinshear("plan " + kDemo + " --json --rate 1e7");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const auto plan = nlohmann::json::parse(r.out);
  ASSERT_EQ(plan["runs"].size(), demo.runs.size());
  double particle_steps = 0;
  for (std::size_t i = 0; i < demo.runs.size(); ++i) {
    const auto& j = plan["runs"][i];
    const auto& planned = demo.runs[i];
    EXPECT_EQ(j["id"], planned.id());
    EXPECT_EQ(j["nu"], planned.spec.scene.nu);
    EXPECT_EQ(j["particles"], planned.particle_count());
    EXPECT_EQ(j["steps"], planned.steps());
    EXPECT_EQ(j["torque_form"], "tau_scaled");
    EXPECT_DOUBLE_EQ(j["estimated_seconds"].get<double>(), planned.particle_steps() / 1e7);
    particle_steps += planned.particle_steps();
  }
  EXPECT_EQ(plan["totals"]["runs"], demo.runs.size());
  EXPECT_DOUBLE_EQ(plan["totals"]["particle_steps"].get<double>(), particle_steps);
  EXPECT_DOUBLE_EQ(plan["totals"]["estimated_core_hours"].get<double>(),
                   particle_steps / 1e7 / 3600);
}

TEST(PlanCommand, AnAutoWarmUpIsCountedAtItsFirstWindowAndItsBoundIsSaid) {
  const auto path = std::filesystem::temp_directory_path() / "spinshear_plan_auto.toml";
  std::ofstream(path) << "[campaign]\nseed = 1\n[scene]\nbox = 30\nwarmup_strain = \"auto\"\n"
                         "measure_strain = 3\nmax_warmup_strain = 20\n[grid]\nnu = [0.7]\n";
  const Campaign c = load_campaign(path.string());
  ASSERT_EQ(c.runs.size(), 1u);
  const ProcessResult r = spinshear("plan " + path.string() + " --json --rate 1e7");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const auto plan = nlohmann::json::parse(r.out);
  // Counted with the first window's warm-up (strain 2) and one window of strain 3; at most six
  // windows of strain 3 more fit under the cap of 20.
  const double n = static_cast<double>(c.runs[0].particle_count());
  EXPECT_EQ(plan["runs"][0]["steps"], 500000u);
  EXPECT_EQ(plan["runs"][0]["warmup_auto"], true);
  EXPECT_EQ(plan["auto_warmup"]["runs"], 1u);
  EXPECT_DOUBLE_EQ(plan["auto_warmup"]["max_extra_particle_steps"].get<double>(), 1.8e6 * n);
  bool said = false;
  for (const auto& w : plan["warnings"])
    said = said || contains(w.get<std::string>(), "cannot know their warm-up in advance");
  EXPECT_TRUE(said) << plan["warnings"];
  std::filesystem::remove(path);
}

TEST(PlanCommand, ABrokenFileExitsNonZeroWithFileLineKeyAndRange) {
  const auto path = std::filesystem::temp_directory_path() / "spinshear_plan_broken.toml";
  {
    std::ofstream out(path);
    out << "[campaign]\nseed = 1\n[scene]\nboxx = 30\ndt = 0.5\n"
           "[grid]\nnu = [0.3]\nmu = [0.3]\ngamma_dot = [1e-2]\n";
  }
  const ProcessResult r = spinshear("plan " + path.string());
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_TRUE(contains(r.all(), path.string() + ":4: scene.boxx: unknown key")) << r.all();
  EXPECT_TRUE(contains(r.all(), "did you mean 'box'?")) << r.all();
  // The range error of the expanded run comes in the same round as the key error.
  EXPECT_TRUE(contains(r.all(), path.string() + ":5: scene.dt: dt must be in (0, 0.2)")) << r.all();
  EXPECT_TRUE(contains(r.all(), "2 errors in ")) << r.all();
  EXPECT_FALSE(contains(r.all(), "terminate called")) << r.all();
  EXPECT_FALSE(contains(r.all(), "est. core-hours")) << "nothing is planned: " << r.all();
  std::filesystem::remove(path);
}

TEST(PlanCommand, AMissingFileIsAUsageErrorNamingIt) {
  const ProcessResult r = spinshear("plan /nonexistent/campaign.toml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.all(), "'/nonexistent/campaign.toml': no such file")) << r.all();
}

// The disk the plan estimates, against the stores the campaign then writes (docs/schema.md, "Disk
// use").
TEST(DiskPlan, ThePlanEstimatesEachStoreAndTheTotalWithinAFactorOfTwo) {
  TempDir tmp;
  const auto file = tmp.path() / "d.toml";
  test_support::write_text(file, campaign_text("d", 1.0, "[grid]\nnu = [0.5, 0.7]\n"));
  const auto plan = spinshear("plan " + file.string() + " --rate 1e6 --json", tmp.path());
  ASSERT_EQ(plan.exit_code, 0) << plan.all();
  const auto disk = nlohmann::json::parse(plan.out)["disk"];
  ASSERT_EQ(disk["runs"].size(), 2u);
  const auto text = spinshear("plan " + file.string() + " --rate 1e6", tmp.path());
  EXPECT_TRUE(contains(text.out, "disk: about")) << text.out;
  const auto run = spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const CampaignDir dir(tmp.path() / "d.runs");
  double estimated = 0, actual = 0;
  for (const auto& planned : disk["runs"]) {
    const fs::path store = dir.store(planned["id"].get<std::string>());
    ASSERT_TRUE(fs::exists(store));
    const double bytes = static_cast<double>(fs::file_size(store));
    const double collisions = std::stod(scalar(store, "SELECT count(*) FROM collisions"));
    // The rate is a model (measured at other boxes and rates): within a factor of two.
    EXPECT_GT(collisions, 0.5 * planned["collisions"].get<double>());
    EXPECT_LT(collisions, 2.0 * planned["collisions"].get<double>());
    EXPECT_GT(bytes, 0.5 * planned["store_bytes"].get<double>());
    EXPECT_LT(bytes, 2.0 * planned["store_bytes"].get<double>());
    estimated += planned["store_bytes"].get<double>();
    actual += bytes;
  }
  EXPECT_NEAR(disk["run_stores_bytes"].get<double>(), estimated, 1.0);
  EXPECT_GT(actual, 0.5 * estimated);
  EXPECT_LT(actual, 2.0 * estimated);
}

// The collisions `plan` forecasts from the rates it measures per state (ν, μ, e and the torque:
// a throw-away run each), against what the campaign then records: within 30 % at ν = 0.3, 0.7
// and 0.8, e = 0.9, with and without torque (docs/campaigns.md, "Disk"). Small boxes and a fast
// shear rate keep it short; the rate is the campaign's own (dense flows collide more often at a
// slower shear, which a table of one rate cannot know).
TEST(DiskPlan, TheCollisionsForecastFromTheMeasuredRatesAreWithin30PercentOfTheRecorded) {
  TempDir tmp;
  const auto file = tmp.path() / "e.toml";
  test_support::write_text(file, R"([campaign]
name = "e"
seed = 7
[scene]
box = 30.0
dt = 0.01
gamma_dot = 5e-3
restitution = 0.9
warmup_strain = 3.0
measure_strain = 3.0
record = { collisions = true, samples = false, gr = false }
[grid]
nu = [0.3, 0.7, 0.8]
mu = [0.5]
tau_scaled = [0.0, 20.0]
[[override]]
where = { nu = 0.3 }
set = { box = 46.0 }
)");
  const auto plan =
      spinshear("plan " + file.string() + " --json --calibration-seconds 0.1", tmp.path());
  ASSERT_EQ(plan.exit_code, 0) << plan.all();
  const auto disk = nlohmann::json::parse(plan.out)["disk"];
  ASSERT_EQ(disk["runs"].size(), 6u);
  EXPECT_EQ(disk["collision_rates"].size(), 6u) << disk;  // 3 states x 2 torques
  const auto run = spinshear("run " + file.string() + " --jobs 2", tmp.path());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const CampaignDir dir(tmp / "e.runs");
  for (const auto& planned : disk["runs"]) {
    EXPECT_EQ(planned["collision_rate"], "measured") << planned;
    const fs::path store = dir.store(planned["id"].get<std::string>());
    const double recorded = std::stod(scalar(store, "SELECT count(*) FROM collisions"));
    const double forecast = planned["collisions"].get<double>();
    EXPECT_NEAR(forecast / recorded, 1.0, 0.3)
        << planned["id"] << ": forecast " << forecast << ", recorded " << recorded;
  }
}

}  // namespace
}  // namespace spinshear::runner
