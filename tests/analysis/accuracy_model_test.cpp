// The accuracy model of plan --tolerance: error laws fitted to knob series whose deviations are
// known exactly (a synthetic report), its file written and read back, and the planner on a
// two-point campaign: a cheaper setting that honours the tolerance, and --write producing a
// campaign file the reader accepts.
#include "spinshear/planning/accuracy_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>

#include "spinshear/runner/campaign.hpp"
#include "store_fixture.hpp"

namespace spinshear::analysis {
namespace {

using namespace planning;

using testing::TempDir;

// A run of the synthetic state ν = 0.7, μ = 0.3, γ̇ = 1e-3, τ̃/γ̇² = 10 at Δt, L, window.
RunRecord synthetic_run(double dt, double box, double window) {
  RunRecord r;
  r.run_id = "synthetic";
  r.nu = r.nu_requested = 0.7;
  r.mu = 0.3;
  r.gamma_dot = 1e-3;
  r.tau_scaled = 10.0;
  r.tau = 10.0 * 1e-6;
  r.dt = dt;
  r.box = box;
  r.particles = static_cast<std::uint64_t>(std::lround(0.7 * box * box / M_PI));
  r.warmup_steps = static_cast<std::uint64_t>(std::lround(3.0 / (dt * 1e-3)));
  r.measure_steps = static_cast<std::uint64_t>(std::lround(window / (dt * 1e-3)));
  r.steps = r.warmup_steps + r.measure_steps;
  r.cpu_seconds = 2e-8 * static_cast<double>(r.particles) * static_cast<double>(r.steps);
  return r;
}

// A series of one knob whose σ̃_+ deviates by exactly `deviation(value)` with noise `noise`,
// every other quantity left out (not compared).
CostSeries series(Knob knob, const std::vector<double>& values, const std::vector<RunRecord>& runs,
                  const std::function<double(double)>& deviation, double noise,
                  double spread = std::numeric_limits<double>::quiet_NaN()) {
  CostSeries s;
  s.state = "nu = 0.7, mu = 0.3, gamma_dot = 0.001, tau_scaled = 10";
  s.knob = knob;
  s.compared[static_cast<std::size_t>(Quantity::sigma_plus)] = true;
  for (std::size_t k = 0; k < values.size(); ++k) {
    CostPoint p;
    p.knob = knob;
    p.value = values[k];
    p.run = &runs[k];
    p.runs = {&runs[k], &runs[k]};
    p.reference = k + 1 == values.size();
    auto& c = p.quantities[static_cast<std::size_t>(Quantity::sigma_plus)];
    c.value = {1.0, 0.0};
    c.spread = spread;
    c.deviation = {p.reference ? 0.0 : deviation(values[k]), noise};
    s.points.push_back(p);
  }
  return s;
}

struct SyntheticReport {
  std::vector<RunRecord> dt_runs, box_runs, window_runs;
  CostReport report;
};

// Δt bias 10 (Δt² − Δt_ref²), box bias 3 (1/L − 1/L_ref), noise 1e-4; the window series has
// replica spreads 0.02 at L = 60 and W = 2, 5, 10.
void build(SyntheticReport& s) {
  s.dt_runs = {synthetic_run(0.04, 60, 5), synthetic_run(0.02, 60, 5), synthetic_run(0.01, 60, 5)};
  s.box_runs = {synthetic_run(0.02, 30, 5), synthetic_run(0.02, 60, 5), synthetic_run(0.02, 80, 5)};
  s.window_runs = {synthetic_run(0.02, 60, 2), synthetic_run(0.02, 60, 5),
                   synthetic_run(0.02, 60, 10)};
  s.report.series.push_back(series(
      Knob::time_step, {0.04, 0.02, 0.01}, s.dt_runs,
      [](double dt) { return 10.0 * (dt * dt - 0.01 * 0.01); }, 1e-4));
  s.report.series.push_back(series(
      Knob::box, {30, 60, 80}, s.box_runs, [](double L) { return 3.0 * (1 / L - 1 / 80.0); },
      1e-4));
  s.report.series.push_back(series(
      Knob::window, {2, 5, 10}, s.window_runs, [](double) { return 0.0; }, 1e-4, 0.02));
}

TEST(AccuracyModel, FitsTheErrorLawsOfKnownDeviations) {
  SyntheticReport s;
  build(s);
  const AccuracyModel model = fit_accuracy_model(s.report, "synthetic");
  ASSERT_EQ(model.states.size(), 1u);
  const ModelState& m = model.states.front();
  EXPECT_DOUBLE_EQ(m.nu, 0.7);
  EXPECT_TRUE(m.torque);
  EXPECT_DOUBLE_EQ(m.dt_min, 0.01);
  EXPECT_DOUBLE_EQ(m.dt_max, 0.04);
  EXPECT_DOUBLE_EQ(m.box_min, 30);
  EXPECT_DOUBLE_EQ(m.box_max, 80);
  EXPECT_NEAR(m.warmup_strain, 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.window_floor, 2.0);  // no window deviates
  EXPECT_NEAR(m.cpu_seconds_per_particle_step, 2e-8, 1e-20);
  const ErrorLaw& law = m[Quantity::sigma_plus];
  ASSERT_TRUE(law.compared);
  EXPECT_FALSE(m[Quantity::sigma_minus].compared);
  // The exponent of Δt² and the amplitudes, each plus one standard error of its fit: for
  // d_i = c x_i with noise n, σ_c = n / sqrt(Σ x_i²).
  EXPECT_NEAR(law.dt_exponent, 2.0, 1e-9);
  const double x1 = 0.04 * 0.04 - 1e-4, x2 = 0.02 * 0.02 - 1e-4;
  EXPECT_NEAR(law.dt_amplitude, 10.0 + 1e-4 / std::sqrt(x1 * x1 + x2 * x2), 1e-9);
  const double b1 = 1 / 30.0 - 1 / 80.0, b2 = 1 / 60.0 - 1 / 80.0;
  EXPECT_NEAR(law.box_amplitude, 3.0 + 1e-4 / std::sqrt(b1 * b1 + b2 * b2), 1e-9);
  // k: the root mean square of spread √W L over the window series (W = 2, 5, 10).
  EXPECT_NEAR(law.statistics, 0.02 * 60.0 * std::sqrt((2.0 + 5.0 + 10.0) / 3.0), 1e-9);
  // e = a (Δt^p − Δt_ref^p) + b (1/L − 1/L_ref) + k/(√(W R) L), no bias beyond the reference
  EXPECT_NEAR(predicted_error(m, Quantity::sigma_plus, 0.02, 60, 5, 4),
              law.dt_amplitude * (4e-4 - 1e-4) + law.box_amplitude * (1 / 60.0 - 1 / 80.0) +
                  law.statistics / (std::sqrt(5.0 * 4.0) * 60),
              1e-12);
  EXPECT_NEAR(predicted_error(m, Quantity::sigma_plus, 0.005, 100, 5, 1),
              law.statistics / (std::sqrt(5.0) * 100), 1e-12);
  EXPECT_TRUE(std::isnan(predicted_error(m, Quantity::sigma_minus, 0.02, 60, 5, 1)));
}

TEST(AccuracyModel, ASignificantShortWindowDeviationRaisesTheWindowFloor) {
  SyntheticReport s;
  build(s);
  auto& window = s.report.series[2];
  window.points[0].quantities[static_cast<std::size_t>(Quantity::sigma_plus)].deviation = {0.05,
                                                                                           0.01};
  const AccuracyModel model = fit_accuracy_model(s.report, "synthetic");
  EXPECT_DOUBLE_EQ(model.states.front().window_floor, 5.0);
}

// The model shipped next to the campaigns reads, and covers the hard states the accuracy
// campaign measured: ν = 0.1, 0.7 and 0.8, μ = 0.3 and 0.8, with and without torque.
TEST(AccuracyModel, TheShippedModelCoversTheHardStates) {
  const AccuracyModel model =
      read_accuracy_model(std::filesystem::path(SPINSHEAR_CAMPAIGNS_DIR) / "accuracy-model.toml");
  std::set<double> nu, mu;
  std::set<bool> torque;
  for (const ModelState& state : model.states) {
    nu.insert(state.nu);
    mu.insert(state.mu);
    torque.insert(state.torque);
  }
  EXPECT_EQ(nu, (std::set<double>{0.1, 0.7, 0.8}));
  EXPECT_EQ(mu, (std::set<double>{0.3, 0.8}));
  EXPECT_EQ(torque, (std::set<bool>{false, true}));
  EXPECT_FALSE(model.source.empty());
}

TEST(AccuracyModel, TheFileReadsBackAsWritten) {
  SyntheticReport s;
  build(s);
  const AccuracyModel model = fit_accuracy_model(s.report, "synthetic");
  TempDir folder;
  const auto file = folder / "model.toml";
  test_support::write_text(file, accuracy_model_toml(model));
  const AccuracyModel back = read_accuracy_model(file);
  ASSERT_EQ(back.states.size(), 1u);
  const ModelState& a = model.states.front();
  const ModelState& b = back.states.front();
  EXPECT_EQ(b.torque, a.torque);
  EXPECT_NEAR(b.window_floor, a.window_floor, 1e-5 * a.window_floor);
  for (Quantity q : kQuantities) {
    EXPECT_EQ(b[q].compared, a[q].compared) << name(q);
    for (double dt : {0.01, 0.03})
      if (a[q].compared) {
        const double e = predicted_error(a, q, dt, 50, 4, 1);
        EXPECT_NEAR(predicted_error(b, q, dt, 50, 4, 1), e, 1e-5 * e) << name(q);
      }
  }
  // A bad value names the file and the key.
  std::string text = accuracy_model_toml(model);
  text.replace(text.find("\nnu = 0.7"), 9, "\nnu = 1.7");
  test_support::write_text(file, text);
  try {
    read_accuracy_model(file);
    FAIL() << "nu = 1.7 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("model.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("state[1].nu"), std::string::npos) << e.what();
  }
}

// A campaign that measures some states again replaces those states (same ν, μ, torque) and
// keeps the others, and each state says, through the file, what it was fitted from.
TEST(AccuracyModel, AnUpdateReplacesTheStatesMeasuredAgainAndKeepsTheOthers) {
  SyntheticReport s;
  build(s);
  AccuracyModel old = fit_accuracy_model(s.report, "old campaign");
  ModelState dilute = old.states.front();
  dilute.nu = 0.1;
  old.states.push_back(dilute);
  AccuracyModel fresh = fit_accuracy_model(s.report, "dense campaign");
  fresh.states.front().warmup_strain = 10.0;  // what the new measurement changed
  const AccuracyModel updated = update_accuracy_model(old, fresh);
  ASSERT_EQ(updated.states.size(), 2u);
  EXPECT_DOUBLE_EQ(updated.states[0].nu, 0.1);
  EXPECT_EQ(updated.states[0].source, "old campaign");
  EXPECT_DOUBLE_EQ(updated.states[1].nu, 0.7);
  EXPECT_DOUBLE_EQ(updated.states[1].warmup_strain, 10.0);
  EXPECT_EQ(updated.states[1].source, "dense campaign");
  EXPECT_EQ(updated.source, "old campaign; dense campaign");

  TempDir folder;
  const auto file = folder / "model.toml";
  test_support::write_text(file, accuracy_model_toml(updated));
  const AccuracyModel back = read_accuracy_model(file);
  ASSERT_EQ(back.states.size(), 2u);
  EXPECT_EQ(back.states[0].source, "old campaign");
  EXPECT_EQ(back.states[1].source, "dense campaign");
  EXPECT_DOUBLE_EQ(back.states[1].warmup_strain, 10.0);

  // Measured again without torque: the torque state of the same (ν, μ) is kept, with the larger
  // warm-up, statistics and biases of the new measurement (and keeps its own where larger).
  AccuracyModel torque_free = fresh;
  ModelState& f = torque_free.states.front();
  f.torque = false;
  f.tau_scaled = 0;
  f.warmup_strain = 30.0;
  const ErrorLaw own = old.states.front()[Quantity::sigma_plus];
  ErrorLaw& law = f.laws[static_cast<std::size_t>(Quantity::sigma_plus)];
  law.statistics = 3 * own.statistics;
  law.box_amplitude = 2 * own.box_amplitude + 1;
  law.dt_amplitude = 2 * own.dt_amplitude + 1;
  law.dt_exponent = own.dt_exponent;
  ErrorLaw& smaller = f.laws[static_cast<std::size_t>(Quantity::pressure)];
  const ErrorLaw own_pressure = old.states.front()[Quantity::pressure];
  smaller.dt_amplitude = own_pressure.dt_amplitude / 2;
  smaller.box_amplitude = own_pressure.box_amplitude / 2;
  const AccuracyModel raised = update_accuracy_model(old, torque_free);
  ASSERT_EQ(raised.states.size(), 3u);
  const ModelState& kept = raised.states[2];
  EXPECT_TRUE(kept.torque);
  EXPECT_DOUBLE_EQ(kept.warmup_strain, 30.0);
  EXPECT_DOUBLE_EQ(kept[Quantity::sigma_plus].statistics, 3 * own.statistics);
  EXPECT_DOUBLE_EQ(kept[Quantity::sigma_plus].box_amplitude, 2 * own.box_amplitude + 1);
  EXPECT_DOUBLE_EQ(kept[Quantity::sigma_plus].dt_amplitude, 2 * own.dt_amplitude + 1);
  EXPECT_DOUBLE_EQ(kept[Quantity::pressure].dt_amplitude, own_pressure.dt_amplitude);
  EXPECT_DOUBLE_EQ(kept[Quantity::pressure].box_amplitude, own_pressure.box_amplitude);
  EXPECT_DOUBLE_EQ(kept.window_floor, old.states.front().window_floor);
  EXPECT_NE(kept.source.find("raised to dense campaign"), std::string::npos) << kept.source;
  EXPECT_EQ(raised.states[0].source, "old campaign");  // ν = 0.1: another state

  // Raising again by the same measurement changes nothing, not even the source.
  const AccuracyModel again = update_accuracy_model(raised, torque_free);
  EXPECT_EQ(again.states[2].source, kept.source);
  EXPECT_DOUBLE_EQ(again.states[2][Quantity::sigma_plus].dt_amplitude,
                   kept[Quantity::sigma_plus].dt_amplitude);
}

constexpr const char* kTwoPointCampaign = R"(
[campaign]
name = "two-points"
seed = 1

[scene]
box = 200.0
dt = 0.01
gamma_dot = 1e-3
warmup_strain = 20.0
measure_strain = 50.0

[[grid]]
name = "sweep"
nu = [0.7]
mu = [0.3]
tau_scaled = [0.0, 10.0]
)";

// The synthetic state with a torque-free twin, so that both points of kTwoPointCampaign have a
// state of their own torque.
AccuracyModel two_point_model() {
  SyntheticReport s;
  build(s);
  AccuracyModel model = fit_accuracy_model(s.report, "synthetic");
  ModelState without = model.states.front();
  without.torque = false;
  without.tau_scaled = 0;
  model.states.push_back(without);
  return model;
}

TEST(PlanTolerance, ProposesACheaperSettingWithinTheToleranceAndWritesACampaign) {
  const AccuracyModel model = two_point_model();
  TempDir folder;
  test_support::write_text(folder / "accuracy-model.toml", accuracy_model_toml(model));
  test_support::write_text(folder / "two.toml", kTwoPointCampaign);
  const auto written = folder / "two-fast.toml";
  const auto r = testing::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--tolerance", "5%", "--write", written.string()},
      folder.path());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("2 grid points, 2 changed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cheaper"), std::string::npos) << r.out;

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
  const auto alone = testing::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--write", written.string()}, folder.path());
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.err.find("--tolerance"), std::string::npos) << alone.err;
  const auto bad = testing::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--tolerance", "five"}, folder.path());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--tolerance"), std::string::npos) << bad.err;
}

// --confidence K counts the statistical error at K standard errors: the bias terms stay, the
// statistics grow K-fold, and the planner buys the longer windows that keep the bound within the
// tolerance.
TEST(PlanTolerance, AConfidenceOfTwoStandardErrorsBuysLongerWindowsThatKeepTheBound) {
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
    const auto r = testing::run_spinshear(args, folder.path());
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
  const auto alone = testing::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--confidence", "2"}, folder.path());
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.err.find("--tolerance"), std::string::npos) << alone.err;
  const auto wide = testing::run_spinshear(
      {"plan", (folder / "two.toml").string(), "--tolerance", "5%", "--confidence", "9"},
      folder.path());
  EXPECT_NE(wide.exit_code, 0);
  EXPECT_NE(wide.err.find("--confidence"), std::string::npos) << wide.err;
}

}  // namespace
}  // namespace spinshear::analysis
