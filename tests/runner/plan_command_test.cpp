// spinshear plan end to end: what a user types and sees.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "campaign_text.hpp"

namespace spinshear::runner {
namespace {

using testing::contains;

struct Result {
  int exit_code;
  std::string output;
};

Result run(const std::string& arguments, bool merge_stderr = true) {
  const std::string command =
      std::string(SPINSHEAR_BINARY) + " " + arguments + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* pipe = popen(command.c_str(), "r");
  std::string text;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    text.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

const std::string kDemo = std::string(SPINSHEAR_CAMPAIGNS_DIR) + "/demo.toml";

TEST(PlanCommand, ListsEveryRunOfTheDemoAndTheTotals) {
  const Campaign demo = load_campaign(kDemo);
  const Result r = run("plan " + kDemo + " --calibration-seconds 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& planned : demo.runs)
    EXPECT_TRUE(contains(r.output, planned.id())) << planned.id();
  EXPECT_TRUE(contains(r.output, "campaign demo")) << r.output;
  EXPECT_TRUE(contains(r.output, "total                       8")) << r.output;
  EXPECT_TRUE(contains(r.output, "est. core-hours")) << r.output;
  EXPECT_TRUE(contains(r.output, "cost is an estimate")) << r.output;
  EXPECT_TRUE(contains(r.output, "particle-steps/s")) << r.output;
}

TEST(PlanCommand, JsonHasEveryRunWithItsCostAndTheTotals) {
  const Campaign demo = load_campaign(kDemo);
  const Result r = run("plan " + kDemo + " --json --rate 1e7", false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto plan = nlohmann::json::parse(r.output);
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
  const Result r = run("plan " + path.string() + " --json --rate 1e7", false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto plan = nlohmann::json::parse(r.output);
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
  const Result r = run("plan " + path.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, path.string() + ":4: scene.boxx: unknown key")) << r.output;
  EXPECT_TRUE(contains(r.output, "did you mean 'box'?")) << r.output;
  // The range error of the expanded run comes in the same round as the key error.
  EXPECT_TRUE(contains(r.output, path.string() + ":5: scene.dt: dt must be in (0, 0.2)"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "2 errors in ")) << r.output;
  EXPECT_FALSE(contains(r.output, "terminate called")) << r.output;
  EXPECT_FALSE(contains(r.output, "est. core-hours")) << "nothing is planned: " << r.output;
  std::filesystem::remove(path);
}

TEST(PlanCommand, AMissingFileExitsNonZero) {
  const Result r = run("plan /nonexistent/campaign.toml");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "/nonexistent/campaign.toml: cannot open")) << r.output;
}

}  // namespace
}  // namespace spinshear::runner
