// Figure tables from hand-made campaigns: figure 6's theory against Lun's formulas written out
// by hand for d = 2, the skip messages of figures whose runs are missing, and the CSV format.
#include "spinshear/analysis/figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "spinshear/analysis/plots.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/version.hpp"
#include "support/analysis_runs.hpp"
#include "support/csv.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace sa = spinshear::analysis;
namespace test_support = spinshear::test_support;
using test_support::collisions_with_mean_roughness;
using test_support::hand_run;
using test_support::put_summary;

namespace {

// Lun's theory for d = 2, e = 1 (η1 = 1), K = 1/2 (so 2K = 1 and η2 = (1 + β)/6), written out:
//   N = 1/2 + (ν g0/4)(2 + 4η2 − 2η2²) − η2² T_r ν g0 / T_t,
//   D = 4 − 3η2 − η2² + 2 η2² T_r / T_t,
//   μ_k = 2 √(π T_t) ρ / (ν g0) · N/D,  σ_+^(k) = μ_k γ̇,
//   σ_+^(c) = (γ̇/2) g0 ν [(4 + 2η2) ρ √(T_t/π) + (2 + 2η2) μ_k],
//   σ_− = 4 g0 ν ρ √(T_t/π) η2 R,  ρ = ν/π.
struct HandLun {
  double plus_kinetic, plus_contact, minus;
};
HandLun hand_lun(double beta, double nu, double g0, double T_t, double T_r, double gamma_dot,
                 double R) {
  const double rho = nu / std::numbers::pi;
  const double h2 = (1.0 + beta) / 6.0;
  const double N =
      0.5 + nu * g0 / 4.0 * (2.0 + 4.0 * h2 - 2.0 * h2 * h2) - h2 * h2 * T_r * nu * g0 / T_t;
  const double D = 4.0 - 3.0 * h2 - h2 * h2 + 2.0 * h2 * h2 * T_r / T_t;
  const double mu_k = 2.0 * std::sqrt(std::numbers::pi * T_t) * rho / (nu * g0) * N / D;
  const double root = std::sqrt(T_t / std::numbers::pi);
  return {mu_k * gamma_dot,
          0.5 * gamma_dot * g0 * nu * ((4.0 + 2.0 * h2) * rho * root + (2.0 + 2.0 * h2) * mu_k),
          4.0 * g0 * nu * rho * root * h2 * R};
}

// Three torques at ν = 0.7, μ = 0.3 with temperatures and g0 that vary from run to run.
sa::Campaign three_torques(double gamma_dot) {
  sa::Campaign campaign;
  campaign.runs.push_back(
      hand_run("r0", 0.7, 0.3, gamma_dot, 0.0, 7e-6, 2.0e-6, 6.5, 0.0, 6.0e-6, 0.0));
  campaign.runs.push_back(
      hand_run("r1", 0.7, 0.3, gamma_dot, 6e-6, 7.4e-6, 2.6e-6, 6.3, -2.5e-4, 5.8e-6, -2.2e-7));
  campaign.runs.push_back(
      hand_run("r2", 0.7, 0.3, gamma_dot, 1.2e-5, 8.1e-6, 3.3e-6, 6.1, -5.0e-4, 5.9e-6, -4.5e-7));
  return campaign;
}

}  // namespace

TEST(FigureSix, TheoryColumnsMatchLunByHand) {
  const double gamma_dot = 1e-3;
  sa::Campaign campaign = three_torques(gamma_dot);
  const double beta_bar = 0.15;
  for (auto& r : campaign.runs) {
    r.record_collisions = true;
    r.collisions = collisions_with_mean_roughness(beta_bar);
  }
  const sa::Study study = sa::make_study(campaign);
  const sa::Figure f = sa::figure6(study);
  ASSERT_TRUE(f.skipped.empty()) << f.skipped;
  ASSERT_EQ(f.tables.size(), 1u);
  const sa::Table& t = f.tables[0];
  ASSERT_EQ(t.rows().size(), 3u);
  EXPECT_EQ(t.run_ids, (std::vector<std::string>{"r0", "r1", "r2"}));
  for (std::size_t row = 0; row < 3; ++row) {
    SCOPED_TRACE("row " + std::to_string(row));
    const sa::RunRecord& r = campaign.runs[row];  // points sort by τ̃, as pushed
    const double T_t = r.raw("T_t").mean, T_r = r.raw("T_r").mean, g0 = r.raw("g0").mean;
    const double R = r.raw("R").mean;
    EXPECT_NEAR(t.number(row, "beta_bar"), beta_bar, 1e-14);
    const HandLun bar = hand_lun(beta_bar, 0.7, g0, T_t, T_r, gamma_dot, R);
    const double b = 1.0 / (gamma_dot * gamma_dot);
    EXPECT_NEAR(t.number(row, "lun_sigma_plus_kinetic_beta_bar"), bar.plus_kinetic * b,
                1e-12 * bar.plus_kinetic * b);
    EXPECT_NEAR(t.number(row, "lun_sigma_plus_contact_beta_bar"), bar.plus_contact * b,
                1e-12 * bar.plus_contact * b);
    EXPECT_NEAR(t.number(row, "lun_minus_sigma_minus_beta_bar"), -bar.minus * b,
                1e-12 * std::abs(bar.minus) * b + 1e-15);
    const double beta_eff = t.number(row, "beta_eff");
    ASSERT_TRUE(std::isfinite(beta_eff));
    const HandLun eff = hand_lun(beta_eff, 0.7, g0, T_t, T_r, gamma_dot, R);
    EXPECT_NEAR(t.number(row, "lun_sigma_plus_contact_beta_eff"), eff.plus_contact * b,
                1e-12 * eff.plus_contact * b);
    EXPECT_NEAR(t.number(row, "lun_sigma_plus_kinetic_beta_eff"), eff.plus_kinetic * b,
                1e-12 * eff.plus_kinetic * b);
    // The measured columns are the Bagnold values with the signs of the figure.
    EXPECT_NEAR(t.number(row, "minus_r"), -R / gamma_dot, 1e-12);
    EXPECT_NEAR(t.number(row, "minus_sigma_minus_tilde"), -r.raw("sigma_minus").mean * b, 1e-9);
    EXPECT_NEAR(t.number(row, "sigma_plus_contact_tilde"), 0.9 * r.raw("sigma_plus").mean * b,
                1e-9);
  }
  // The run without torque has R = 0: Lun's σ_− vanishes there.
  EXPECT_EQ(t.number(0, "lun_minus_sigma_minus_beta_bar"), 0.0);
  // Three torques of one (ν, μ) are a torque sweep: figures 7 and 8 are drawn for it, whatever ν.
  const sa::Figure seven = sa::figure7(study);
  ASSERT_TRUE(seven.skipped.empty()) << seven.skipped;
  EXPECT_EQ(seven.tables.at(0).rows().size(), 3u);
  ASSERT_TRUE(seven.plot.has_value());
  EXPECT_EQ(seven.plot->panels.size(), 1u);
}

TEST(FigureSeven, KanatanisDissipationByHandAndItsRatioToPhi) {
  // Φ̃_K = 2 μ p̃_c (1/8 + r²)^½ (physics.md §10, d = 2) from each run's measured p_c and R, and
  // its ratio to the measured Φ̃ = (σ_+ γ̇ + 2 σ_− R)/γ̇³.
  sa::Campaign campaign;
  const double gamma_dot = 1e-3, mu = 0.8;
  campaign.runs.push_back(
      hand_run("k0", 0.8, mu, gamma_dot, 0.0, 7e-6, 2e-6, 20.0, 0.0, 4e-5, 0.0));
  campaign.runs.push_back(
      hand_run("k1", 0.8, mu, gamma_dot, 6e-6, 7e-6, 2e-6, 20.0, -6e-4, 4.5e-5, -1e-6));
  const sa::Study study = sa::make_study(campaign);
  const sa::Figure f = sa::figure7(study);
  ASSERT_TRUE(f.skipped.empty()) << f.skipped;
  const sa::Table& t = f.tables.at(0);
  ASSERT_EQ(t.rows().size(), 2u);
  for (std::size_t row = 0; row < 2; ++row) {
    SCOPED_TRACE("row " + std::to_string(row));
    const sa::RunRecord& r = campaign.runs[row];
    const double g2 = gamma_dot * gamma_dot, g3 = g2 * gamma_dot;
    const double p_c = r.raw("pressure_contact").mean / g2, minus_r = -r.raw("R").mean / gamma_dot;
    const double phi =
        (r.raw("sigma_plus").mean * gamma_dot + 2.0 * r.raw("sigma_minus").mean * r.raw("R").mean) /
        g3;
    const double phi_k = 2.0 * mu * p_c * std::sqrt(0.125 + minus_r * minus_r);
    EXPECT_NEAR(t.number(row, "minus_r"), minus_r, 1e-12);
    EXPECT_NEAR(t.number(row, "Phi_tilde"), phi, 1e-9 * phi);
    EXPECT_NEAR(t.number(row, "Phi_K_tilde"), phi_k, 1e-12 * phi_k);
    EXPECT_NEAR(t.number(row, "Phi_K_over_Phi"), phi_k / phi, 1e-12 * phi_k / phi);
    EXPECT_GT(t.number(row, "Phi_K_over_Phi_err"), 0.0);
  }
  // At r = 0: Φ̃_K = μ p̃_c / √2 exactly.
  EXPECT_NEAR(t.number(0, "Phi_K_tilde"),
              mu * 2.8 * 4e-5 / (gamma_dot * gamma_dot) / std::sqrt(2.0), 1e-9);
  // The table says what Φ_K leaves out, and the picture says so too.
  bool explained = false;
  for (const std::string& note : t.notes)
    explained = explained || note.find(
                                 "leaves out the slip of the velocity and spin "
                                 "fluctuations") != std::string::npos;
  EXPECT_TRUE(explained);
  ASSERT_TRUE(f.plot.has_value());
  ASSERT_FALSE(f.plot->footnotes.empty());
  EXPECT_NE(f.plot->footnotes.back().find("not a fit"), std::string::npos);
}

// With a dashpot (e < 1): Φ̃ = D̃ + D̃_n, the panel shows all three, a note gives the dashpot's
// share, and Φ_K (friction only) is compared with D̃.
TEST(FigureSeven, WithADashpotTheBookShowsBothSinksAndPhiKMeetsTheFrictionPart) {
  sa::Campaign campaign;
  const double gamma_dot = 1e-3, mu = 0.5, g3 = 1e-9;
  for (const double tau : {0.0, 6e-6}) {
    auto r = hand_run(tau == 0.0 ? "e0" : "e1", 0.6, mu, gamma_dot, tau, 7e-6, 2e-6, 8.0,
                      tau == 0.0 ? 0.0 : -6e-4, 4e-5, tau == 0.0 ? 0.0 : -1e-6);
    r.restitution = 0.9;
    r.state["restitution"] = 0.9;
    const double phi = r.raw("Phi").mean;
    put_summary(r, "dissipation", 0.6 * phi, 0.01 * phi, 3);
    put_summary(r, "dissipation_normal", 0.4 * phi, 0.01 * phi, 3);
    campaign.runs.push_back(std::move(r));
  }
  const sa::Study study = sa::make_study(campaign);
  const sa::Figure f = sa::figure7(study);
  ASSERT_TRUE(f.skipped.empty()) << f.skipped;
  const sa::Table& t = f.tables.at(0);
  ASSERT_TRUE(t.has_column("D_n_tilde"));
  ASSERT_EQ(t.rows().size(), 2u);
  for (std::size_t row = 0; row < 2; ++row) {
    const sa::RunRecord& r = campaign.runs[row];
    const double phi = r.raw("Phi").mean / g3;
    EXPECT_NEAR(t.number(row, "D_n_tilde"), 0.4 * phi, 1e-9 * phi);
    EXPECT_NEAR(t.number(row, "dashpot_share"), 0.4, 1e-12);
    EXPECT_NEAR(t.number(row, "Phi_K_over_D"), t.number(row, "Phi_K_tilde") / (0.6 * phi), 1e-9);
  }
  bool share = false;
  for (const std::string& note : t.notes)
    share = share || note ==
                         "nu = 0.6, mu = 0.5, e = 0.9: the dashpot takes 40 to 40 % of Phi~ "
                         "(D_n~ / Phi~); Phi_K is compared with D~";
  EXPECT_TRUE(share);
  ASSERT_EQ(f.plot->panels.size(), 1u);
  std::vector<std::string> titles;
  for (const auto& c : f.plot->panels[0].curves) titles.push_back(c.title);
  EXPECT_EQ(titles[0], "Φ̃ = D̃ + D̃_n, simulation");
  EXPECT_EQ(titles[1], "D̃, friction power (what Φ_K predicts)");
  EXPECT_EQ(titles[2], "D̃_n, normal dashpot");
  EXPECT_EQ(f.plot->panels[0].title, "ν = 0.6, μ = 0.5, e = 0.9");
}

TEST(FigureFive, BetaEffOnABoundIsMarkedAndHasNoErrorBar) {
  // Lun's σ_+ grows with β; a single untorqued run measured at twice σ_+^th(β = 1) pins β_eff at
  // +1. The three-torque series of figure six stays inside.
  const double gamma_dot = 1e-3;
  sa::Campaign campaign = three_torques(gamma_dot);
  const HandLun at_one = hand_lun(1.0, 0.85, 30.0, 1e-5, 3e-6, gamma_dot, 0.0);
  const double pinned_sigma_plus = 2.0 * (at_one.plus_contact + at_one.plus_kinetic);
  campaign.runs.push_back(
      hand_run("pinned", 0.85, 0.3, gamma_dot, 0.0, 1e-5, 3e-6, 30.0, 0.0, pinned_sigma_plus, 0.0));
  const sa::Study study = sa::make_study(campaign);
  const sa::Figure f = sa::figure5(study);
  ASSERT_TRUE(f.skipped.empty()) << f.skipped;
  const sa::Table& t = f.tables.at(0);
  ASSERT_EQ(t.rows().size(), 2u);
  const std::size_t inside = t.number(0, "nu_requested") == 0.7 ? 0 : 1, pinned = 1 - inside;
  EXPECT_EQ(t.number(inside, "beta_eff_at_bound"), 0.0);
  EXPECT_TRUE(std::isfinite(t.number(inside, "beta_eff_err")));
  EXPECT_EQ(t.number(pinned, "beta_eff_at_bound"), 1.0);
  EXPECT_NEAR(t.number(pinned, "beta_eff"), 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(t.number(pinned, "beta_eff_err")));  // empty cell, not a zero
  // C_min = (σ_+^th(1)/σ_+^sim − 1)² = (1/2 − 1)².
  EXPECT_NEAR(t.number(pinned, "C_min"), 0.25, 1e-9);
  // Drawn apart: the plain β_eff curve holds only ν = 0.7, the bound curve only ν = 0.85, without
  // an error bar, and a footnote says what the triangles mean.
  ASSERT_TRUE(f.plot.has_value());
  const auto& curves = f.plot->panels.at(0).curves;
  int plain = 0, bound = 0;
  for (const auto& c : curves) {
    if (c.title.rfind("β_{eff} (stresses)", 0) == 0) {
      ++plain;
      ASSERT_EQ(c.points.size(), 1u);
      EXPECT_NEAR(c.points[0].x, 0.7, 0.01);
    }
    if (c.title.find("at the bound +1") != std::string::npos) {
      ++bound;
      ASSERT_EQ(c.points.size(), 1u);
      EXPECT_NEAR(c.points[0].x, 0.85, 0.01);
      EXPECT_NEAR(c.points[0].y, 1.0, 1e-9);
      EXPECT_TRUE(std::isnan(c.points[0].y_error));
    }
  }
  EXPECT_EQ(plain, 1);
  EXPECT_EQ(bound, 1);
  EXPECT_NE(f.plot->footnotes.back().find("outside [−1, 1]"), std::string::npos);
}

TEST(Figures, SkippedFiguresSayWhatTheyNeedInTermsOfTheData) {
  sa::Campaign campaign;
  campaign.runs.push_back(hand_run("only", 0.5, 0.3, 1e-3, 0.0, 5e-6, 1e-6, 3.0, 0.0, 2e-6, 0.0));
  campaign.runs[0].record_collisions = true;
  campaign.runs[0].collisions = collisions_with_mean_roughness(0.1);
  const sa::Study study = sa::make_study(campaign);
  const auto figures = sa::build_figures(study);
  ASSERT_EQ(figures.size(), sa::figure_descriptions().size());
  for (std::size_t k = 0; k < figures.size(); ++k)
    EXPECT_EQ(figures[k].number, sa::figure_descriptions()[k].number);
  const std::string found = "found nu = 0.5, mu = 0.3 (1 sheared of 1 points)";
  EXPECT_EQ(
      figures[0].skipped,
      "figure 1 needs sheared runs of one (nu, mu) at two or more shear rates gamma_dot; " + found);
  EXPECT_EQ(figures[6].skipped,
            "figure 7 needs a torque sweep: sheared runs of one (nu, mu) at two or more torques "
            "tau_scaled; " +
                found);
  EXPECT_NE(figures[7].skipped.find("figure 8 needs a torque sweep"), std::string::npos);
  // A single untorqued sheared run with collisions and g0 feeds figures 2 to 6, whatever its ν.
  for (int k : {1, 2, 3, 4, 5}) {
    EXPECT_TRUE(figures[k].skipped.empty()) << figures[k].skipped;
    EXPECT_TRUE(figures[k].plot.has_value()) << "figure " << k + 1;
  }
  EXPECT_TRUE(figures[0].tables.empty());
  EXPECT_FALSE(figures[0].plot.has_value());
  // β̄ = 0.1 exactly, and the low-density g0 uses the corrected coefficient.
  const sa::Table& five = figures[4].tables.at(0);
  EXPECT_NEAR(five.number(0, "beta_bar"), 0.1, 1e-14);
  const sa::Table& g0 = figures[1].tables.at(0);
  EXPECT_NEAR(g0.number(0, "g0_low_density"),
              1.0 + 0.5 * (8.0 / 3.0 - 2.0 * std::sqrt(3.0) / std::numbers::pi), 1e-14);

  // One shear rate is not a collapse: figure 1 names the series it left out and why.
  campaign.runs.push_back(
      hand_run("one-rate", 0.7, 0.3, 1e-2, 0.0, 5e-4, 1e-4, 6.0, 0.0, 6e-4, 0.0));
  campaign.runs.push_back(
      hand_run("two-rate", 0.7, 0.3, 2e-2, 0.0, 2e-3, 4e-4, 6.0, 0.0, 2.4e-3, 0.0));
  const sa::Study with_rates = sa::make_study(campaign);
  const sa::Figure one = sa::figure1(with_rates);
  ASSERT_TRUE(one.skipped.empty()) << one.skipped;
  EXPECT_EQ(one.tables.at(0).rows().size(), 2u);
  ASSERT_EQ(one.notes.size(), 1u);
  EXPECT_EQ(one.notes[0],
            "nu = 0.5, mu = 0.3 left out: sheared at one rate only (gamma_dot = {0.001}), so there "
            "is no collapse to show");
}

// A study of one's own (ν ∈ {0.5, 0.7}, μ = 0.3, τ̃/γ̇² ∈ {0, 10}, two replicas): every figure is
// built from both series, and --nu / --mu choose among them.
TEST(Figures, AnyStudyFeedsEveryFigureFromEverySeries) {
  sa::Campaign campaign;
  const double gamma_dot = 1e-3;
  for (double nu : {0.5, 0.7})
    for (double tau_scaled : {0.0, 10.0})
      for (int replica : {0, 1}) {
        const double tau = tau_scaled * gamma_dot * gamma_dot;
        const double R = -0.02 * tau_scaled * gamma_dot * (1.0 + 0.01 * replica);
        auto r = hand_run("n" + std::to_string(nu) + "t" + std::to_string(tau_scaled) + "r" +
                              std::to_string(replica),
                          nu, 0.3, gamma_dot, tau, 6e-6, 2e-6, nu < 0.6 ? 2.5 : 5.5, R, 5e-6 * nu,
                          -0.25 * nu / std::numbers::pi * 0.5 * tau);
        r.replica = static_cast<std::uint64_t>(replica);
        r.record_collisions = true;
        r.collisions = collisions_with_mean_roughness(0.2);
        campaign.runs.push_back(std::move(r));
      }
  const sa::Study study = sa::make_study(campaign);
  ASSERT_EQ(study.points.size(), 4u);
  const auto figures = sa::build_figures(study);
  auto series_in = [](const sa::Table& t) {
    std::set<double> nus;
    for (std::size_t r = 0; r < t.rows().size(); ++r) nus.insert(t.number(r, "nu_requested"));
    return nus;
  };
  const std::set<double> both{0.5, 0.7};
  // Figure 3 is at R = 0 (the untorqued runs), figure 6, 7, 8 against −r: all from both series.
  for (int k : {3, 4, 5, 6, 7, 8}) {
    SCOPED_TRACE("figure " + std::to_string(k));
    const sa::Figure& f = figures[static_cast<std::size_t>(k - 1)];
    ASSERT_TRUE(f.skipped.empty()) << f.skipped;
    EXPECT_EQ(series_in(f.tables.at(0)), both);
  }
  EXPECT_EQ(figures[5].tables[0].rows().size(), 4u);  // two points per series
  EXPECT_EQ(figures[7].tables[1].rows().size(), 2u);  // a coefficient row per series
  EXPECT_EQ(figures[6].plot->panels.size(), 2u);      // a Φ̃ panel per series
  EXPECT_EQ(figures[7].plot->panels.size(), 4u);      // σ̃_+ and −σ̃_− per series
  // One shear rate: figure 1 is skipped and says what it needs and what the data holds.
  EXPECT_NE(figures[0].skipped.find("found nu = 0.5, mu = 0.3 (2 sheared of 2 points); nu = 0.7"),
            std::string::npos)
      << figures[0].skipped;

  // --nu 0.5: only that series, and the runs left out are named.
  sa::FigureOptions only;
  only.nu = {0.5};
  const sa::Study half = sa::make_study(campaign, only);
  ASSERT_EQ(half.notices.size(), 1u);
  EXPECT_EQ(half.notices[0], "4 run(s) outside the chosen nu {0.5} left out");
  EXPECT_EQ(series_in(sa::figure6(half).tables.at(0)), std::set<double>{0.5});
  // --mu 0.8 matches nothing.
  sa::FigureOptions none;
  none.mu = {0.8};
  EXPECT_TRUE(sa::make_study(campaign, none).points.empty());
}

// A parameter beyond ν and μ (here Δt, as restitution or any other of the registry) separates
// series, names them in notes, legends and key columns, and orders the runs table.
TEST(Figures, EveryStateParameterThatDiffersSeparatesAndNamesTheSeries) {
  sa::Campaign campaign;
  const double gamma_dot = 1e-3;
  for (double dt : {0.02, 0.01})
    for (double tau_scaled : {10.0, 0.0}) {
      const double tau = tau_scaled * gamma_dot * gamma_dot;
      auto r = hand_run("d" + std::to_string(dt) + "t" + std::to_string(tau_scaled), 0.7, 0.3,
                        gamma_dot, tau, 6e-6, 2e-6, 5.5, -0.02 * tau_scaled * gamma_dot, 3.5e-6,
                        -0.25 * 0.7 / std::numbers::pi * 0.5 * tau);
      r.dt = dt;
      r.state["dt"] = dt;
      put_summary(r, "psi6_local", 0.5 + dt, 0.01, 0);
      put_summary(r, "Z", 3.0 + tau_scaled / 10.0, 0.1, 0);
      campaign.runs.push_back(std::move(r));
    }
  const sa::Study study = sa::make_study(campaign);
  ASSERT_EQ(study.points.size(), 4u);
  ASSERT_EQ(study.analyses.size(), 2u);  // not one (ν, μ) series: Δt differs
  EXPECT_EQ(study.named, (std::vector<std::string>{"dt"}));
  EXPECT_EQ(sa::series_name(study.analyses[0], false), "nu = 0.7, mu = 0.3, dt = 0.01");
  EXPECT_EQ(sa::series_name(study.analyses[1], true), "ν = 0.7, μ = 0.3, Δt = 0.02");
  for (const auto& a : study.analyses) EXPECT_EQ(a.points.size(), 2u);
  const auto at = study.series_with({{"dt", 0.02}});
  ASSERT_EQ(at.size(), 1u);
  EXPECT_EQ(std::get<double>(at[0]->state.at("dt")), 0.02);

  const sa::Figure seven = sa::figure7(study);
  ASSERT_TRUE(seven.skipped.empty()) << seven.skipped;
  ASSERT_TRUE(seven.tables.at(0).has_column("dt"));
  ASSERT_EQ(seven.plot->panels.size(), 2u);
  EXPECT_EQ(seven.plot->panels[0].title, "ν = 0.7, μ = 0.3, Δt = 0.01");
  // Figure 9: no curve joins two torques or two Δt.
  const sa::Figure nine = sa::figure9(study);
  ASSERT_TRUE(nine.skipped.empty()) << nine.skipped;
  std::set<std::string> z_curves;
  for (const auto& c : nine.plot->panels.at(1).curves) {
    EXPECT_EQ(c.points.size(), 1u) << c.title;
    z_curves.insert(c.title);
  }
  EXPECT_EQ(z_curves.size(), 4u);
  EXPECT_TRUE(z_curves.count("Z, μ = 0.3, τ̃/γ̇² = 10, Δt = 0.02")) << *z_curves.begin();

  // The runs table: every state parameter, the windows, in the grid's order (τ̃ before Δt).
  const sa::Table runs = sa::runs_table(study);
  for (const char* column :
       {"dt", "box", "restitution", "friction_rule", "warmup_steps", "measure_steps"})
    EXPECT_TRUE(runs.has_column(column)) << column;
  std::vector<std::string> order;
  for (std::size_t r = 0; r < runs.rows().size(); ++r)
    order.push_back(std::get<std::string>(runs.cell(r, "run_id")));
  EXPECT_EQ(order, (std::vector<std::string>{"d0.010000t0.000000", "d0.020000t0.000000",
                                             "d0.010000t10.000000", "d0.020000t10.000000"}));
}

// A box chosen per density (the demo's L = 45 at ν = 0.3, L = 30 at ν = 0.7) is a state of its
// own at each ν, but follows ν: the curves across ν stay whole, one per μ.
TEST(Figures, AStateParameterThatFollowsNuLeavesTheCurvesAcrossNuWhole) {
  sa::Campaign campaign;
  const double gamma_dot = 1e-3;
  for (double mu : {0.3, 0.8})
    for (const auto& [nu, box] : {std::pair{0.3, 45.0}, std::pair{0.7, 30.0}}) {
      auto r = hand_run("n" + std::to_string(nu) + "m" + std::to_string(mu), nu, mu, gamma_dot, 0.0,
                        6e-6, 2e-6, 5.5, 0.0, 3.5e-6, 0.0);
      r.box = box;
      r.state["box"] = box;
      put_summary(r, "psi6_local", 0.2 + nu, 0.01, 0);
      put_summary(r, "Z", 3.0 * nu, 0.1, 0);
      campaign.runs.push_back(std::move(r));
    }
  const sa::Study study = sa::make_study(campaign);
  ASSERT_EQ(study.analyses.size(), 4u);  // (ν, μ, L) states: four series
  const sa::Figure nine = sa::figure9(study);
  ASSERT_TRUE(nine.skipped.empty()) << nine.skipped;
  std::set<std::string> z_curves;
  for (const auto& c : nine.plot->panels.at(1).curves) {
    EXPECT_EQ(c.points.size(), 2u) << c.title;  // ν = 0.3 and 0.7 on one curve
    z_curves.insert(c.title);
  }
  EXPECT_EQ(z_curves, (std::set<std::string>{"Z, μ = 0.3", "Z, μ = 0.8"}));
}

TEST(Figures, CsvHasCommentsUnitsAndEmptyMissingCells) {
  sa::Table t("example", "an example table");
  t.column("nu", "1", "area fraction")
      .column_with_error("p_tilde", "1", "pressure")
      .column("label", "-", "text");
  t.row().set("nu", 0.7).set("p_tilde", sa::Estimate{12.5, 0.25}).set("label", std::string("a, b"));
  t.row().set("nu", 0.8).set("p_tilde", sa::Estimate{});
  t.run_ids = {"abc", "def"};
  t.notes = {"something is missing"};
  const std::string text = sa::csv_text(t, {"campaign.sqlite"});
  EXPECT_EQ(text,
            "# spinshear example: an example table\n"
            "# code_version: " +
                std::string(spinshear::code_version()) +
                "\n"
                "# source: campaign.sqlite\n"
                "# runs (2): abc def\n"
                "# note: something is missing\n"
                "# units: 1,1,1,-\n"
                "# columns: *_err is the standard error of the column before it; empty = not "
                "available; units on the line above (docs/analysis.md)\n"
                "nu,p_tilde,p_tilde_err,label\n"
                "0.7,12.5,0.25,\"a, b\"\n"
                "0.8,,,\n");
  EXPECT_THROW(t.set("no_such_column", 1.0), std::out_of_range);
}

// Without shear the profile deviation is undefined: the store keeps 0 in its NOT NULL column,
// the analysis reads NaN (an empty cell of the tables); a sheared run keeps its value.
TEST(RunRecords, TheProfileDeviationWithoutShearIsNaN) {
  test_support::TempDir dir;
  auto stored = [&](double gamma_dot, const char* name) {
    spinshear::schema::RunSpec spec;
    spec.scene.nu = 0.5;
    spec.scene.box = 12;
    spec.scene.gamma_dot = gamma_dot;
    spec.protocol.warmup_steps = 200;
    spec.protocol.measure_steps = 400;
    spec.protocol.sample_interval = 20;
    const auto file = dir.path() / name;
    spinshear::runner::execute_run(spec, file);
    return sa::load_campaign({file}).runs.at(0);
  };
  EXPECT_TRUE(std::isnan(stored(0.0, "still.sqlite").profile_deviation));
  const double sheared = stored(1e-2, "sheared.sqlite").profile_deviation;
  EXPECT_TRUE(std::isfinite(sheared));
  EXPECT_GT(sheared, 0.0);
}
