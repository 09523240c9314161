// Planning to a tolerance: the proposals of planning/tolerance_plan.hpp as a library (per grid
// point the cheapest setting that the model says reaches the tolerance, the campaign text with
// them as overrides), and `spinshear plan --tolerance` over them as a user types it.
#include "spinshear/planning/tolerance_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "support/accuracy_models.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::planning {
namespace {

using test_support::kTwoPointCampaign;
using test_support::TempDir;
using test_support::two_point_model;

double window_of(const runner::PlannedRun& run) {
  const auto& scene = run.spec.scene;
  return static_cast<double>(run.spec.protocol.measure_steps) * scene.dt * scene.gamma_dot;
}

TEST(TolerancePlan, EachGridPointGetsTheCheapestSettingTheModelSaysReachesTheTolerance) {
  const AccuracyModel model = two_point_model();
  const runner::Campaign campaign = runner::parse_campaign(kTwoPointCampaign, "two.toml");
  const std::vector<ToleranceProposal> proposals = propose(campaign, model, 0.05, 1.0);
  ASSERT_EQ(proposals.size(), 2u);
  const ModelState& state = model.states.front();
  for (const ToleranceProposal& p : proposals) {
    EXPECT_TRUE(p.covered) << p.note;
    EXPECT_TRUE(p.sheared);
    EXPECT_EQ(p.replicas, 1u);
    EXPECT_LT(p.seconds, p.file_seconds) << p.run->grid;
    EXPECT_LE(p.worst_error, 1.0 + 1e-12) << p.worst_quantity;
    EXPECT_LE(p.dt, state.dt_max);
    EXPECT_GE(p.box, state.box_min);
    EXPECT_GE(p.window, state.window_floor);
    EXPECT_DOUBLE_EQ(p.warmup, state.warmup_strain);
    // Every quantity the model compares, at every state the point is judged by, stays within
    // its tolerance (β_eff: twice the base, averaged over the sheared points of its series).
    for (const ModelState& m : model.states)
      EXPECT_LE(predicted_error(m, Quantity::sigma_plus, p.dt, p.box, p.window, 1),
                tolerance_of(Quantity::sigma_plus, 0.05) + 1e-12);
  }
  // The torque-free point is judged by the torque-free state, the other by the torque's.
  EXPECT_NE(proposals[0].states.find("no torque"), std::string::npos) << proposals[0].states;
  EXPECT_NE(proposals[1].states.find("torque (tau_scaled"), std::string::npos)
      << proposals[1].states;
}

TEST(TolerancePlan, AHigherConfidenceBuysLongerWindowsAndATighterToleranceCostsMore) {
  const AccuracyModel model = two_point_model();
  const runner::Campaign campaign = runner::parse_campaign(kTwoPointCampaign, "two.toml");
  const auto at_one = propose(campaign, model, 0.05, 1.0);
  const auto at_two = propose(campaign, model, 0.05, 2.0);
  const auto tight = propose(campaign, model, 0.02, 1.0);
  ASSERT_EQ(at_two.size(), at_one.size());
  for (std::size_t k = 0; k < at_one.size(); ++k) {
    EXPECT_GE(at_two[k].seconds, at_one[k].seconds);
    EXPECT_GE(tight[k].seconds, at_one[k].seconds);
  }
  EXPECT_EQ(standard_errors(1.0), "1 standard error");
  EXPECT_EQ(standard_errors(1.5), "1.5 standard errors");
}

TEST(TolerancePlan, APointNoModelStateCoversKeepsTheFilesSettings) {
  AccuracyModel model = two_point_model();
  for (ModelState& s : model.states) s.cpu_seconds_per_particle_step = 0;  // no cost to judge by
  const runner::Campaign campaign = runner::parse_campaign(kTwoPointCampaign, "two.toml");
  for (const ToleranceProposal& p : propose(campaign, model, 0.05, 1.0)) {
    EXPECT_FALSE(p.covered);
    EXPECT_NE(p.note.find("the file's settings are kept"), std::string::npos) << p.note;
    EXPECT_DOUBLE_EQ(p.dt, p.run->spec.scene.dt);
    EXPECT_DOUBLE_EQ(p.box, p.run->spec.scene.box);
    EXPECT_DOUBLE_EQ(p.window, window_of(*p.run));
  }
}

TEST(TolerancePlan, TheAdjustedCampaignReadsBackWithTheProposedSettings) {
  const AccuracyModel model = two_point_model();
  const runner::Campaign campaign = runner::parse_campaign(kTwoPointCampaign, "two.toml");
  const std::vector<ToleranceProposal> proposals = propose(campaign, model, 0.05, 1.5);
  const std::string text = adjusted_campaign_text(kTwoPointCampaign, campaign, proposals,
                                                  "two-fast", 0.05, 1.5, "accuracy-model.toml");
  EXPECT_NE(text.find("--tolerance 5% --confidence 1.5 with the accuracy model "
                      "accuracy-model.toml"),
            std::string::npos)
      << text;
  const runner::Campaign fast = runner::parse_campaign(text, "two-fast.toml");
  EXPECT_EQ(fast.name, "two-fast");
  ASSERT_EQ(fast.runs.size(), proposals.size());
  for (std::size_t k = 0; k < proposals.size(); ++k) {
    const ToleranceProposal& p = proposals[k];
    const runner::PlannedRun& run = fast.runs[k];
    EXPECT_EQ(run.spec.scene.dt, p.dt);
    EXPECT_EQ(run.spec.scene.box, p.box);
    EXPECT_NEAR(window_of(run), p.window, run.spec.scene.dt * run.spec.scene.gamma_dot);
    EXPECT_EQ(run.spec.scene.tau, campaign.runs[k].spec.scene.tau);
  }
}

// The two-point model with twins measured at e = 0.9 whose statistics are 1.5 times larger: the
// points at e = 0.9 need longer windows than those at e = 1.
AccuracyModel model_with_damped_states() {
  AccuracyModel model = two_point_model();
  for (ModelState s : two_point_model().states) {
    s.restitution = 0.9;
    for (ErrorLaw& law : s.laws) law.statistics *= 1.5;
    model.states.push_back(s);
  }
  return model;
}

// The run of `c` at (ν, e, τ̃/γ̇²); fails the test when there is not exactly one.
const runner::PlannedRun* run_at(const runner::Campaign& c, double nu, double e, double ts) {
  const runner::PlannedRun* found = nullptr;
  std::size_t n = 0;
  for (const runner::PlannedRun& run : c.runs)
    if (run.spec.scene.nu == nu && run.spec.scene.restitution == e &&
        std::abs(run.spec.tau_scaled() - ts) <= 1e-9 * std::max(1.0, std::abs(ts))) {
      found = &run;
      ++n;
    }
  EXPECT_EQ(n, 1u) << "nu " << nu << ", e " << e << ", tau_scaled " << ts;
  return found;
}

// Several blocks: an override finds its point by the blocks that give the run. Blocks a and b
// have the same axes, and b's points are damped by an override of the file; c repeats a's point
// (one run, listed under a). Without the blocks in `where`, b's proposal would also set a's run.
TEST(TolerancePlan, WithSeveralBlocksEachOverrideNamesTheBlocksOfItsRun) {
  const AccuracyModel model = model_with_damped_states();
  const std::string text = R"(
[campaign]
name = "blocks"
seed = 1

[scene]
box = 200.0
dt = 0.01
gamma_dot = 1e-3
warmup_strain = 20.0
measure_strain = 50.0

[[grid]]
name = "a"
nu = [0.7]
mu = [0.3]
tau_scaled = [0.0]

[[grid]]
name = "b"
nu = [0.7]
mu = [0.3]
tau_scaled = [0.0]

[[grid]]
name = "c"
nu = [0.7]
mu = [0.3]
tau_scaled = [0.0]

[[override]]
where = { grid = "b" }
set = { restitution = 0.9 }
)";
  const runner::Campaign campaign = runner::parse_campaign(text, "blocks.toml");
  ASSERT_EQ(campaign.runs.size(), 2u);
  EXPECT_EQ(campaign.runs[0].blocks, (std::vector<std::string>{"a", "c"}));
  const std::vector<ToleranceProposal> proposals = propose(campaign, model, 0.05, 1.0);
  ASSERT_EQ(proposals.size(), 2u);
  EXPECT_NE(proposals[0].window, proposals[1].window);  // e = 1 and e = 0.9 need different ones
  const std::string written =
      adjusted_campaign_text(text, campaign, proposals, "blocks-fast", 0.05, 1.0, "m.toml");
  EXPECT_NE(written.find("where = { grid = [\"a\", \"c\"], nu = 0.7"), std::string::npos)
      << written;
  EXPECT_NE(written.find("where = { grid = \"b\", nu = 0.7"), std::string::npos) << written;
  const runner::Campaign fast = runner::parse_campaign(written, "blocks-fast.toml");
  ASSERT_EQ(fast.runs.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(fast.runs[k].spec.scene.restitution, campaign.runs[k].spec.scene.restitution);
    EXPECT_NEAR(window_of(fast.runs[k]), proposals[k].window, 1e-9 * proposals[k].window) << k;
  }
}

// The accuracy-model campaign of a new user: e = 0.9 and e = 1 at two densities. Each grid
// point's override names its e, so the written campaign gives each e its own proposal (without
// e in `where`, the e = 1 override, later in the file, set both); the points whose state the
// model never measured (here ν = 0.8, beyond the model's ν = 0.7) are flagged in the table and
// in the file; and `plan` reads the written file with both e's runs apart.
TEST(PlanCommand, AWrittenCampaignKeepsTwoRestitutionsApartAndFlagsTheUnmeasuredStates) {
  TempDir folder;
  test_support::write_text(folder / "accuracy-model.toml",
                           accuracy_model_toml(model_with_damped_states()));
  std::string text = kTwoPointCampaign;
  text.replace(text.find("nu = [0.7]"), 10, "nu = [0.7, 0.8]");
  text.replace(text.find("mu = [0.3]"), 10, "mu = [0.3]\nrestitution = [0.9, 1.0]");
  test_support::write_text(folder / "e.toml", text);
  const auto written = folder / "e-fast.toml";
  const auto r = test_support::run_spinshear(
      {"plan", (folder / "e.toml").string(), "--tolerance", "5%", "--write", written.string()},
      folder.path());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find(" restitution "), std::string::npos) << "e is a column: " << r.out;
  std::size_t flagged_rows = 0, measured_rows = 0;
  std::istringstream table(r.out);
  for (std::string line; std::getline(table, line);) {
    if (line.rfind("sweep ", 0) != 0) continue;
    flagged_rows += line.find(" beyond ") != std::string::npos;
    measured_rows += line.find(" ok ") != std::string::npos;
    EXPECT_EQ(line.find(" beyond ") != std::string::npos, line.find(" 0.8 ") != std::string::npos)
        << "flagged where nu = 0.8: " << line;
  }
  EXPECT_EQ(flagged_rows, 4u) << r.out;
  EXPECT_EQ(measured_rows, 4u) << r.out;

  const std::string file = test_support::read_text(written);
  std::size_t flagged_blocks = 0;
  for (std::size_t at = file.find("# beyond the model's measured states"); at != std::string::npos;
       at = file.find("# beyond the model's measured states", at + 1))
    ++flagged_blocks;
  EXPECT_EQ(flagged_blocks, 4u) << file;
  EXPECT_NE(file.find("#   nu = 0.8 outside the measured nu in [0.7, 0.7] (0.1 above)"),
            std::string::npos)
      << file;
  EXPECT_NE(file.find("tau_scaled = 10, restitution = 0.9 }"), std::string::npos) << file;

  const AccuracyModel model = read_accuracy_model(folder / "accuracy-model.toml");
  const runner::Campaign campaign = runner::load_campaign(folder / "e.toml");
  const runner::Campaign fast = runner::load_campaign(written);
  ASSERT_EQ(fast.runs.size(), 8u);
  const std::vector<ToleranceProposal> proposals = propose(campaign, model, 0.05, 1.0);
  ASSERT_EQ(proposals.size(), 8u);
  for (const ToleranceProposal& p : proposals) {
    const engine::Scene& s = p.run->spec.scene;
    const runner::PlannedRun* run = run_at(fast, s.nu, s.restitution, p.run->spec.tau_scaled());
    ASSERT_NE(run, nullptr);
    EXPECT_EQ(run->spec.scene.dt, p.dt);
    EXPECT_EQ(run->spec.scene.box, p.box);
    EXPECT_NEAR(window_of(*run), p.window, run->spec.scene.dt * run->spec.scene.gamma_dot);
  }
  // The two e have different proposals (the noisier e = 0.9 needs more particle-steps): the test
  // would see a file where one e's override won for both.
  const runner::PlannedRun* damped = run_at(fast, 0.7, 0.9, 10.0);
  const runner::PlannedRun* elastic = run_at(fast, 0.7, 1.0, 10.0);
  ASSERT_TRUE(damped != nullptr && elastic != nullptr);
  EXPECT_NE(std::make_pair(damped->spec.scene.box, window_of(*damped)),
            std::make_pair(elastic->spec.scene.box, window_of(*elastic)));
  EXPECT_GT(damped->particle_steps(), elastic->particle_steps());  // noisier: it costs more

  // `plan` reads and expands the written file: eight runs, four at each e.
  const auto again =
      test_support::run_spinshear({"plan", written.string(), "--rate", "1e7"}, folder.path());
  ASSERT_EQ(again.exit_code, 0) << again.err << again.out;
  EXPECT_NE(again.out.find("campaign e-fast"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("8 runs"), std::string::npos) << again.out;
  std::size_t at_09 = 0;
  for (const runner::PlannedRun& run : fast.runs) at_09 += run.spec.scene.restitution == 0.9;
  EXPECT_EQ(at_09, 4u);
}

// A point beyond the measured states is judged by the nearest ones, and says where and by how
// much: another e, μ outside the μ measured at that density, ν outside the measured densities.
TEST(TolerancePlan, APointBeyondTheMeasuredStatesIsWarnedAboutWithTheDistance) {
  const AccuracyModel model = two_point_model();  // ν = 0.7, μ = 0.3, e = 1
  std::string text = kTwoPointCampaign;
  text.replace(text.find("nu = [0.7]"), 10, "nu = [0.7, 0.6]");
  text.replace(text.find("mu = [0.3]"), 10, "mu = [0.3, 0.5]\nrestitution = [1.0, 0.9]");
  const runner::Campaign campaign = runner::parse_campaign(text, "far.toml");
  const std::vector<ToleranceProposal> proposals = propose(campaign, model, 0.05, 1.0);
  ASSERT_EQ(proposals.size(), 16u);
  std::size_t measured = 0;
  for (const ToleranceProposal& p : proposals) {
    const engine::Scene& s = p.run->spec.scene;
    auto has = [&](const std::string& part) {
      for (const std::string& w : p.warnings)
        if (w.find(part) != std::string::npos) return true;
      return false;
    };
    SCOPED_TRACE(p.states + " for nu " + std::to_string(s.nu) + ", mu " + std::to_string(s.mu) +
                 ", e " + std::to_string(s.restitution));
    EXPECT_EQ(has("e = 0.9 judged by states measured at e = 1 (0.1 away)"), s.restitution == 0.9);
    EXPECT_EQ(has("mu = 0.5 beyond the mu = 0.3 measured at nu = 0.7 (0.2 away)"), s.mu == 0.5);
    EXPECT_EQ(has("nu = 0.6 outside the measured nu in [0.7, 0.7] (0.1 below)"), s.nu == 0.6);
    if (p.warnings.empty()) ++measured;
    EXPECT_LE(p.warnings.size(), 3u);
  }
  EXPECT_EQ(measured, 2u);  // ν = 0.7, μ = 0.3, e = 1, with and without torque

  // A model state measured at e = 0.9 judges the e = 0.9 points itself, without the warning.
  AccuracyModel damped = model;
  for (ModelState s : model.states) {
    s.restitution = 0.9;
    damped.states.push_back(s);
  }
  for (const ToleranceProposal& p : propose(campaign, damped, 0.05, 1.0)) {
    const double e = p.run->spec.scene.restitution;
    EXPECT_EQ(p.states.find("e = 0.9") != std::string::npos, e == 0.9) << p.states;
    for (const std::string& w : p.warnings)
      EXPECT_EQ(w.find("judged by states measured at e"), std::string::npos) << w;
  }
  // The restitution survives the model's file.
  TempDir folder;
  test_support::write_text(folder / "m.toml", accuracy_model_toml(damped));
  const AccuracyModel back = read_accuracy_model(folder / "m.toml");
  ASSERT_EQ(back.states.size(), damped.states.size());
  std::size_t at_09 = 0;
  for (const ModelState& s : back.states) at_09 += s.restitution == 0.9;
  EXPECT_EQ(at_09, model.states.size());
}

// The command over the library: its table and totals, --write, and the options it refuses.
TEST(PlanCommand, ProposesACheaperSettingWithinTheToleranceAndWritesACampaign) {
  const AccuracyModel model = two_point_model();
  TempDir folder;
  test_support::write_text(folder / "accuracy-model.toml", accuracy_model_toml(model));
  test_support::write_text(folder / "two.toml", kTwoPointCampaign);
  const auto written = folder / "two-fast.toml";
  const auto r = test_support::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--tolerance", "5%", "--write", written.string()},
      folder.path());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("2 grid points, 2 changed"), std::string::npos) << r.out;
  // The proposal is cheaper here, and says so as a factor >= 1; the replicas' column is "reps".
  EXPECT_NE(r.out.find("× less expensive than the file's"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("cheaper"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" reps |"), std::string::npos) << r.out;

  // The written file is a campaign the reader accepts, named after itself, whose runs have the
  // proposed settings: cheaper than the file's and within 5 % by the model.
  const runner::Campaign original = runner::load_campaign(folder / "two.toml");
  const runner::Campaign fast = runner::load_campaign(written);
  EXPECT_EQ(fast.name, "two-fast");
  ASSERT_EQ(fast.runs.size(), 2u);
  EXPECT_LT(fast.particle_steps(), original.particle_steps() / 4);
  for (const runner::PlannedRun& run : fast.runs) {
    const auto& scene = run.spec.scene;
    const double window =
        static_cast<double>(run.spec.protocol.measure_steps) * scene.dt * scene.gamma_dot;
    EXPECT_LE(scene.dt, model.states.front().dt_max);
    EXPECT_GE(scene.box, model.states.front().box_min);
    EXPECT_GE(window, model.states.front().window_floor);
    for (const ModelState& state : model.states)
      EXPECT_LE(predicted_error(state, Quantity::sigma_plus, scene.dt, scene.box, window, 1),
                0.05 + 1e-12);
  }
  // --write needs --tolerance; a tolerance must be a fraction or a percentage.
  const auto alone = test_support::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--write", written.string()}, folder.path());
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.err.find("--tolerance"), std::string::npos) << alone.err;
  const auto bad = test_support::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--tolerance", "five"}, folder.path());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--tolerance"), std::string::npos) << bad.err;
}

// Without --model and without a model beside the campaign, plan --tolerance takes the one the
// clone ships (campaigns/, above build/<preset>/bin/), and warns on stderr per grid point where
// the point lies beyond the model's states: here e = 0.9 against states measured at e = 1.
TEST(PlanCommand, WithoutAModelBesideTheFileTheShippedOneIsUsedAndItsLimitsAreWarnedAbout) {
  TempDir folder;
  std::string text = kTwoPointCampaign;
  text.replace(text.find("mu = [0.3]"), 10, "mu = [0.3]\nrestitution = [0.9]");
  test_support::write_text(folder / "damped.toml", text);
  const auto r = test_support::run_spinshear(
      {"plan", (folder / "damped.toml").string(), "--tolerance", "5%"}, folder.path());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const std::string shipped = std::filesystem::path(SPINSHEAR_CAMPAIGNS_DIR "/accuracy-model.toml")
                                  .lexically_normal()
                                  .string();
  EXPECT_NE(r.out.find("by the accuracy model " + shipped), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 grid point(s) lie beyond the model's measured states"), std::string::npos)
      << r.out;
  std::size_t warnings = 0;
  for (std::size_t at = r.err.find("spinshear plan: warning: sweep (nu = 0.7, mu = 0.3, e = 0.9");
       at != std::string::npos; at = r.err.find("spinshear plan: warning: sweep", at + 1)) {
    ++warnings;
    const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
    EXPECT_NE(line.find("e = 0.9 judged by states measured at e = 1 (0.1 away)"), std::string::npos)
        << line;
  }
  EXPECT_EQ(warnings, 2u) << r.err;

  // A model given that does not exist is refused by name.
  const auto missing =
      test_support::run_spinshear({"plan", (folder / "damped.toml").string(), "--tolerance", "5%",
                                   "--model", (folder / "none.toml").string()},
                                  folder.path());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--model"), std::string::npos) << missing.err;
}

// With no model beside the campaign, none installed beside the binary and no clone above it,
// plan --tolerance is a usage error that names what it looked for, each place, and --model.
// The binary runs from a prefix of its own (PREFIX/bin/spinshear with no PREFIX/share, and no
// campaigns/ beside PREFIX's folder, where bin/ of build/<preset>/bin/ finds the clone's).
TEST(PlanCommand, WithoutAnyModelTheErrorNamesWhatAndWhereItLookedAndHowToGiveOne) {
  namespace fs = std::filesystem;
  TempDir folder;
  const fs::path bin = folder / "away" / "prefix" / "bin";
  fs::create_directories(bin);
  fs::copy_file(SPINSHEAR_BINARY, bin / "spinshear");
  fs::create_directories(folder / "study");
  test_support::write_text(folder / "study" / "two.toml", kTwoPointCampaign);
  test_support::ProcessOptions options;
  options.program = (bin / "spinshear").string();
  const auto r = test_support::run_spinshear(
      {"plan", (folder / "study" / "two.toml").string(), "--tolerance", "5%"}, folder.path(),
      options);
  EXPECT_EQ(r.exit_code, 2) << r.err << r.out;
  const std::string expected =
      "--model: no accuracy model found: looked for accuracy-model.toml beside the campaign " +
      (folder / "study" / "accuracy-model.toml").string() + ", installed " +
      (folder / "away" / "prefix" / "share" / "spinshear" / "campaigns" / "accuracy-model.toml")
          .string() +
      ", in the clone " + (folder / "campaigns" / "accuracy-model.toml").string() +
      "; give --model FILE, e.g. the clone's campaigns/accuracy-model.toml";
  EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("proposed"), std::string::npos) << "nothing planned: " << r.out;

  // The same binary finds a model put where it said it looked (installed).
  fs::create_directories(folder / "away" / "prefix" / "share" / "spinshear" / "campaigns");
  test_support::write_text(
      folder / "away" / "prefix" / "share" / "spinshear" / "campaigns" / "accuracy-model.toml",
      accuracy_model_toml(two_point_model()));
  const auto found = test_support::run_spinshear(
      {"plan", (folder / "study" / "two.toml").string(), "--tolerance", "5%"}, folder.path(),
      options);
  EXPECT_EQ(found.exit_code, 0) << found.err << found.out;
  EXPECT_NE(found.out.find("share/spinshear/campaigns/accuracy-model.toml"), std::string::npos)
      << found.out;
}

// --confidence K counts the statistical error at K standard errors: the bias terms stay, the
// statistics grow K-fold, and the planner buys the longer windows that keep the bound within the
// tolerance.
TEST(PlanCommand, AConfidenceOfTwoStandardErrorsBuysLongerWindowsThatKeepTheBound) {
  const AccuracyModel model = two_point_model();
  const ModelState& state = model.states.front();
  const double bias = predicted_error(state, Quantity::sigma_plus, 0.02, 60, 1e300, 1);
  const double one = predicted_error(state, Quantity::sigma_plus, 0.02, 60, 5, 1);
  EXPECT_NEAR(predicted_error(state, Quantity::sigma_plus, 0.02, 60, 5, 1, 2.0) - bias,
              2 * (one - bias), 1e-12);

  TempDir folder;
  test_support::write_text(folder / "accuracy-model.toml", accuracy_model_toml(model));
  test_support::write_text(folder / "two.toml", kTwoPointCampaign);
  const auto plan = [&](const std::string& confidence, const std::filesystem::path& written) {
    std::vector<std::string> args = {
        "plan", (folder / "two.toml").string(), "--tolerance", "5%", "--write", written.string()};
    if (!confidence.empty()) args.insert(args.end(), {"--confidence", confidence});
    const auto r = test_support::run_spinshear(args, folder.path());
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    return r;
  };
  const auto one_se = plan("", folder / "one.toml");
  const auto two_se = plan("2", folder / "two-se.toml");
  EXPECT_NE(one_se.out.find("at 1 standard error"), std::string::npos) << one_se.out;
  EXPECT_NE(two_se.out.find("at 2 standard errors"), std::string::npos) << two_se.out;
  const runner::Campaign at_one = runner::load_campaign(folder / "one.toml");
  const runner::Campaign at_two = runner::load_campaign(folder / "two-se.toml");
  EXPECT_GT(at_two.particle_steps(), at_one.particle_steps());
  for (const runner::PlannedRun& run : at_two.runs) {
    const auto& scene = run.spec.scene;
    const double window =
        static_cast<double>(run.spec.protocol.measure_steps) * scene.dt * scene.gamma_dot;
    for (const ModelState& m : model.states)
      for (Quantity q : kQuantities) {
        const double e = predicted_error(m, q, scene.dt, scene.box, window, 1, 2.0);
        if (std::isfinite(e)) {
          EXPECT_LE(e, tolerance_of(q, 0.05) + 1e-12) << name(q);
        }
      }
  }
  // The file says how it was planned.
  EXPECT_NE(test_support::read_text(folder / "two-se.toml").find("--confidence 2"),
            std::string::npos);

  // --confidence needs --tolerance and lies within [0.5, 4].
  const auto alone = test_support::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--confidence", "2"}, folder.path());
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.err.find("--tolerance"), std::string::npos) << alone.err;
  const auto wide = test_support::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--tolerance", "5%", "--confidence", "9"},
      folder.path());
  EXPECT_NE(wide.exit_code, 0);
  EXPECT_NE(wide.err.find("--confidence"), std::string::npos) << wide.err;
}

}  // namespace
}  // namespace spinshear::planning
