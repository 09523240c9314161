// How a study's series are formed and keyed. The resolutions Δt and L split a series only in a
// resolution study (one physical point at several values); a planned study, which picks them
// per point (`plan --tolerance`), keeps its torque sweeps and rate series whole (docs/analysis.md,
// "How runs are matched to figures"). A study of many torque sweeps keeps figure 9's key short.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/plot_spec.hpp"
#include "spinshear/analysis/run_points.hpp"

namespace spinshear::analysis {
namespace {

// A complete run of the state (ν = 0.7, μ = 0.3, γ̇, τ̃/γ̇², Δt, L): only what grouping reads.
RunRecord state_only(double gamma_dot, double tau_scaled, double dt, double box) {
  RunRecord r;
  r.run_id = fmt::format("g{}t{}d{}L{}", gamma_dot, tau_scaled, dt, box);
  r.nu = r.nu_requested = 0.7;
  r.mu = 0.3;
  r.gamma_dot = gamma_dot;
  r.tau = tau_scaled * gamma_dot * gamma_dot;
  r.tau_scaled = tau_scaled;
  r.dt = dt;
  r.box = box;
  r.status = schema::RunStatus::complete;
  r.state = {{"nu_requested", 0.7}, {"mu", 0.3}, {"gamma_dot", gamma_dot}, {"tau", r.tau},
             {"box", box},          {"dt", dt},  {"restitution", 1.0},
             {"friction_rule", std::string("capped")}};
  return r;
}

// The fast study's ν = 0.7, μ = 0.3: Δt 0.02 without torque, 0.015 with it, L = 80, at three
// rates; the plan chose each.
std::vector<RunRecord> planned_study() {
  std::vector<RunRecord> runs;
  for (double gamma_dot : {5e-4, 1e-3, 2e-3}) runs.push_back(state_only(gamma_dot, 0.0, 0.02, 80));
  for (double tau_scaled : {3.0, 6.0, 9.0}) runs.push_back(state_only(1e-3, tau_scaled, 0.015, 80));
  return runs;
}

TEST(StudySeries, APlannedStudyKeepsOneSeriesPerPhysicalState) {
  const std::vector<RunRecord> runs = planned_study();
  const auto points = group_replicas(runs);
  ASSERT_EQ(points.size(), 6u);
  const auto series = group_series(points);
  ASSERT_EQ(series.size(), 1u);  // not a Δt = 0.02 "sweep" of three untorqued rates
  EXPECT_EQ(series[0].points.size(), 6u);
  EXPECT_EQ(series[0].state.count("dt"), 0u);
  EXPECT_EQ(series[0].state.count("box"), 0u);

  Campaign campaign;
  campaign.runs = runs;
  const Study study = make_study(campaign);
  ASSERT_EQ(study.analyses.size(), 1u);
  EXPECT_TRUE(study.named.empty());  // no "Δt = 0.015" in the legends
  EXPECT_EQ(series_name(study.analyses[0], true), "ν = 0.7, μ = 0.3");
}

TEST(StudySeries, OnePhysicalPointAtTwoTimeStepsKeepsThemApart) {
  std::vector<RunRecord> runs = planned_study();
  runs.push_back(state_only(1e-3, 3.0, 0.01, 80));  // τ̃/γ̇² = 3 again, at Δt = 0.01
  const auto points = group_replicas(runs);
  ASSERT_EQ(points.size(), 7u);
  const auto series = group_series(points);
  ASSERT_EQ(series.size(), 3u);  // Δt = 0.01, 0.015 and 0.02: a resolution study
  for (const Series& s : series) {
    ASSERT_EQ(s.state.count("dt"), 1u);
    EXPECT_EQ(s.state.count("box"), 0u);  // L is one value throughout: not swept
  }
  Campaign campaign;
  campaign.runs = runs;
  const Study study = make_study(campaign);
  EXPECT_EQ(study.named, (std::vector<std::string>{"dt"}));
}

TEST(StudySeries, TwoBoxesAtOnePointAreASizeStudy) {
  std::vector<RunRecord> runs = planned_study();
  runs.push_back(state_only(1e-3, 0.0, 0.02, 120));  // the untorqued point again, L = 120
  const auto series = group_series(group_replicas(runs));
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].state.count("box"), 1u);
  EXPECT_EQ(series[0].state.count("dt"), 0u);  // Δt differs only between physical points
}

TEST(StudySeries, FigureNineKeysEveryTorqueOfASmallStudyAndGreysTheTorquesOfALargeOne) {
  auto with_structure = [](RunRecord r) {
    SummaryValue v;
    v.raw = {0.3, 0.01};
    v.bagnold = v.raw;
    v.converged = true;
    for (const char* name : {"psi6_local", "psi6_global", "crystalline_fraction", "Z"})
      r.summaries[name] = v;
    return r;
  };
  auto keys = [](const Figure& f) {
    std::vector<std::string> titles;
    for (const PlotCurve& c : f.plot->panels.at(0).curves)
      if (c.style == CurveStyle::line && !c.title.empty()) titles.push_back(c.title);
    return titles;
  };
  Campaign small;
  for (const RunRecord& r : planned_study()) small.runs.push_back(with_structure(r));
  const Figure few = figure9(make_study(small));
  ASSERT_TRUE(few.skipped.empty()) << few.skipped;
  EXPECT_EQ(keys(few).size(), 6u);  // three rates untorqued, three torques: a key each

  Campaign large = small;
  for (double tau_scaled = 12.0; tau_scaled <= 40.0; tau_scaled += 2.0)
    large.runs.push_back(with_structure(state_only(1e-3, tau_scaled, 0.015, 80)));
  const Figure many = figure9(make_study(large));
  ASSERT_TRUE(many.skipped.empty()) << many.skipped;
  EXPECT_EQ(keys(many), (std::vector<std::string>{"μ = 0.3, γ̇ = 0.0005, τ̃ = 0",
                                                  "μ = 0.3, γ̇ = 0.001, τ̃ = 0",
                                                  "μ = 0.3, γ̇ = 0.002, τ̃ = 0",
                                                  "torqued (τ̃ ≠ 0), every sweep"}));
  std::size_t torqued_rows = 0;  // the table still names each torque
  const Table& table = many.tables.at(0);
  for (std::size_t r = 0; r < table.rows().size(); ++r)
    if (std::get<double>(table.cell(r, "tau_scaled")) != 0.0) ++torqued_rows;
  EXPECT_EQ(torqued_rows, 3u + 15u);
}

}  // namespace
}  // namespace spinshear::analysis
