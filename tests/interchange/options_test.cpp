// The new options where runs are asked for: `simulate --record snapshots --snapshot-every`
// and `record = { snapshots = STEPS }` in a campaign.
#include <gtest/gtest.h>

#include "spinshear/runner/campaign.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::run_spinshear;
using test_support::TempDir;

std::vector<std::string> simulate_into(const std::filesystem::path& db,
                                       std::vector<std::string> extra) {
  std::vector<std::string> arguments = {"simulate",
                                        "--quiet",
                                        "--db",
                                        db.string(),
                                        "--box",
                                        "20",
                                        "--gamma-dot",
                                        "1e-2",
                                        "--warmup-strain",
                                        "0.2",
                                        "--measure-strain",
                                        "0.4",
                                        "--sample-every",
                                        "20"};
  arguments.insert(arguments.end(), extra.begin(), extra.end());
  return arguments;
}

TEST(SnapshotOptions, SimulateRecordsFramesThatExportLists) {
  TempDir dir;
  const auto db = dir / "run.sqlite";
  const auto run = run_spinshear(
      simulate_into(db, {"--record", "gr,snapshots", "--snapshot-every", "2000"}), dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(test_support::dump(db, "SELECT step, final FROM snapshots ORDER BY step"),
            (std::vector<std::string>{"2000|0", "4000|0", "6000|1"}));
  EXPECT_NE(test_support::scalar(db, "SELECT canonical FROM runs").find("record_snapshots=2000"),
            std::string::npos);
}

TEST(SnapshotOptions, SimulateWithoutThemKeepsTheFinalFrameAndTheRunId) {
  TempDir dir;
  const auto db = dir / "run.sqlite";
  ASSERT_EQ(run_spinshear(simulate_into(db, {}), dir.path()).exit_code, 0);
  EXPECT_EQ(test_support::dump(db, "SELECT step, final FROM snapshots"),
            (std::vector<std::string>{"6000|1"}));
  EXPECT_EQ(test_support::scalar(db, "SELECT canonical FROM runs").find("snapshot"),
            std::string::npos);
}

TEST(SnapshotOptions, SimulateNamesWhatIsMissing) {
  TempDir dir;
  const auto db = dir / "run.sqlite";
  const auto no_interval = run_spinshear(simulate_into(db, {"--record", "snapshots"}), dir.path());
  EXPECT_EQ(no_interval.exit_code, 2);
  EXPECT_NE(no_interval.err.find("invalid --record: snapshots need --snapshot-every"),
            std::string::npos)
      << no_interval.err;
  const auto no_item = run_spinshear(simulate_into(db, {"--snapshot-every", "100"}), dir.path());
  EXPECT_EQ(no_item.exit_code, 2);
  EXPECT_NE(no_item.err.find("--snapshot-every needs snapshots in --record"), std::string::npos)
      << no_item.err;
  EXPECT_FALSE(std::filesystem::exists(db));
}

const char* const kCampaign = R"([campaign]
name = "frames"
seed = 1

[scene]
box = 20
gamma_dot = 1e-2
record = { snapshots = 500 }

[grid]
nu = [0.5]
mu = [0.3]
)";

TEST(SnapshotOptions, ACampaignRecordTableTakesSnapshots) {
  const runner::Campaign c = runner::parse_campaign(kCampaign, "frames.toml");
  ASSERT_EQ(c.runs.size(), 1u);
  EXPECT_EQ(c.runs[0].spec.snapshot_every, 500u);
  // As a strain: 0.25 at gamma_dot dt = 1e-4 is 2500 steps.
  std::string strain = kCampaign;
  strain.replace(strain.find("snapshots = 500"), 15, "snapshots = 0.25");
  EXPECT_EQ(runner::parse_campaign(strain, "frames.toml").runs[0].spec.snapshot_every, 2500u);
  std::string text = kCampaign;
  text.replace(text.find("snapshots = 500"), 15, "snapshots = 0");
  try {
    runner::parse_campaign(text, "frames.toml");
    FAIL() << "snapshots = 0 was accepted";
  } catch (const runner::CampaignError& e) {
    ASSERT_FALSE(e.diagnostics().empty());
    EXPECT_EQ(e.diagnostics()[0].key, "scene.record.snapshots");
    EXPECT_NE(e.diagnostics()[0].to_string().find("an integer >= 1 [steps], or a strain > 0"),
              std::string::npos)
        << e.diagnostics()[0].to_string();
  }
  // A strain without shear: the error names the key and says what to give instead.
  std::string unsheared = strain;
  unsheared.replace(unsheared.find("gamma_dot = 1e-2"), 16,
                    "gamma_dot = 0\nwarmup_time = 10\nmeasure_time = 10");
  try {
    runner::parse_campaign(unsheared, "frames.toml");
    FAIL() << "a snapshot strain without shear was accepted";
  } catch (const runner::CampaignError& e) {
    ASSERT_FALSE(e.diagnostics().empty());
    EXPECT_EQ(e.diagnostics()[0].key, "scene.record.snapshots");
    EXPECT_NE(e.diagnostics()[0].message.find("give it as steps"), std::string::npos)
        << e.diagnostics()[0].to_string();
  }
}

}  // namespace
}  // namespace spinshear::schema
