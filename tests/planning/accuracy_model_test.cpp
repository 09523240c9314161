// The accuracy model of plan --tolerance: error laws fitted to knob series whose deviations are
// known exactly (a synthetic report, support/accuracy_models.hpp), its file written and read
// back, and a model updated by a second campaign.
#include "spinshear/planning/accuracy_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>

#include "spinshear/runner/campaign.hpp"
#include "support/accuracy_models.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::analysis {
namespace {

using namespace planning;

using test_support::build;
using test_support::series;
using test_support::SyntheticReport;
using test_support::TempDir;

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

}  // namespace
}  // namespace spinshear::analysis
