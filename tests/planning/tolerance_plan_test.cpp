// Planning to a tolerance: the proposals of planning/tolerance_plan.hpp as a library (per grid
// point the cheapest setting that the model says reaches the tolerance, the campaign text with
// them as overrides), and `spinshear plan --tolerance` over them as a user types it.
#include "spinshear/planning/tolerance_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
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
  const std::string text = adjusted_campaign_text(kTwoPointCampaign, proposals, "two-fast", 0.05,
                                                  1.5, "accuracy-model.toml");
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
