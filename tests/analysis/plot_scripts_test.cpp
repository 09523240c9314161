// The gnuplot scripts of the figures: axis ranges that follow the data but stop at the physical
// bounds, and one unit per axis pair.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/plots.hpp"
#include "support/analysis_runs.hpp"

namespace sa = spinshear::analysis;
using spinshear::test_support::collisions_with_mean_roughness;
using spinshear::test_support::hand_run;
using spinshear::test_support::put_summary;

namespace {

// The axes of one panel as its gnuplot script sets them.
struct ScriptAxis {
  std::string label, range;  ///< "ν (area fraction)", "[0:0.95]"
  double low = std::nan(""), high = std::nan("");
};
struct ScriptPanel {
  std::string title;
  ScriptAxis x, y;
};

std::string quoted_text(const std::string& line) {
  const auto a = line.find('\''), b = line.rfind('\'');
  return a == std::string::npos || b <= a ? "" : line.substr(a + 1, b - a - 1);
}

std::vector<ScriptPanel> script_panels(const std::string& script) {
  std::vector<ScriptPanel> panels;
  std::istringstream in(script);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("set title ", 0) == 0) panels.push_back({quoted_text(line), {}, {}});
    if (panels.empty()) continue;
    for (const char axis : {'x', 'y'}) {
      ScriptAxis& a = axis == 'x' ? panels.back().x : panels.back().y;
      if (line.rfind(std::string("set ") + axis + "label ", 0) == 0) a.label = quoted_text(line);
      if (line.rfind(std::string("set ") + axis + "range [", 0) == 0) {
        a.range = line.substr(line.find('['));
        const auto colon = a.range.find(':');
        const std::string lo = a.range.substr(1, colon - 1);
        const std::string hi = a.range.substr(colon + 1, a.range.size() - colon - 2);
        if (lo != "*") a.low = std::stod(lo);
        if (hi != "*") a.high = std::stod(hi);
      }
    }
  }
  return panels;
}

// A study with what makes axes go wrong: a g0, a Z and an |ψ6| whose error bars cross their
// physical bounds, three densities, two torques and two restitutions at each.
sa::Campaign awkward_campaign() {
  sa::Campaign campaign;
  const double gamma_dot = 1e-3;
  for (double nu : {0.3, 0.5, 0.7})
    for (double tau_scaled : {0.0, 10.0})
      for (double e : {1.0, 0.9}) {
        const double tau = tau_scaled * gamma_dot * gamma_dot;
        std::string id = "n";  // appended: GCC 12 warns falsely (-Wrestrict) on "n" + …
        id += std::to_string(nu) + "t" + std::to_string(tau_scaled) + "e" + std::to_string(e);
        auto r = hand_run(id, nu, 0.3, gamma_dot, tau, 6e-6, 2e-6, 1.0 + 8 * nu,
                          -0.02 * tau_scaled * gamma_dot, 5e-6 * nu,
                          -0.25 * nu / std::numbers::pi * 0.5 * tau);
        r.restitution = e;
        r.state["restitution"] = e;
        if (nu < 0.4) put_summary(r, "g0", 1.2, 2.0, 0);  // its bar reaches g0 = −0.8
        put_summary(r, "Z", nu < 0.4 ? 0.5 : 4 * nu, nu < 0.4 ? 1.0 : 0.1, 0);
        put_summary(r, "psi6_local", nu < 0.6 ? 0.3 : 0.9, nu < 0.6 ? 0.05 : 0.3, 0);
        put_summary(r, "psi6_global", 0.5 * nu, 0.02, 0);
        put_summary(r, "crystalline_fraction", nu, 0.05, 0);
        r.record_collisions = true;
        r.collisions = collisions_with_mean_roughness(0.2);
        campaign.runs.push_back(std::move(r));
      }
  return campaign;
}

}  // namespace

// Axis ranges follow the data (its points and error bars, with a margin) but stop at the
// physical bounds: g0, Z, n_int, P ≥ 0, ν and |ψ6| within [0, 1].
TEST(PlotScripts, RangesFollowTheDataAndNeverPassAPhysicalBound) {
  const sa::Study study = sa::make_study(awkward_campaign());
  const sa::Gnuplot gnuplot{"gnuplot", "pngcairo", sa::PictureFormat::png};
  std::map<int, std::vector<ScriptPanel>> panels;
  for (const sa::Figure& f : sa::build_figures(study)) {
    if (!f.plot) continue;
    // gnuplot draws the combining macron of a title's second line (β̄) into its first line, a
    // stray "_" (figure 5's title had one): the lines after the first hold none.
    for (const std::string& line : f.plot->footnotes)
      EXPECT_EQ(line.find("\u0304"), std::string::npos) << "figure " << f.number << ": " << line;
    panels[f.number] = script_panels(sa::plot_script(f, "out.png", gnuplot));
    for (const ScriptPanel& p : panels[f.number]) {
      SCOPED_TRACE("figure " + std::to_string(f.number) + ", " + p.title + ": " + p.y.label + " " +
                   p.y.range + " against " + p.x.label + " " + p.x.range);
      // Every axis of a quantity that cannot be negative starts at 0 or above.
      for (const ScriptAxis* a : {&p.x, &p.y})
        for (const char* bounded : {"g_0", "Z ", "P(", "n_{int}", "ν (area", "|ψ_6|", "Φ̃"})
          if (a->label.rfind(bounded, 0) == 0) {
            EXPECT_FALSE(a->low < 0.0) << a->label << " " << a->range;
          }
      if (p.x.label.rfind("ν (area", 0) == 0) {
        EXPECT_FALSE(p.x.high > 1.0) << p.x.range;
      }
    }
  }
  ASSERT_TRUE(panels.count(2) && panels.count(9) && panels.count(3) && panels.count(4));
  // Figure 2: g0 from its bound (the bar of ν = 0.3 reaches −0.8) to the data and a margin.
  const ScriptPanel& g0 = panels[2].at(0);
  EXPECT_EQ(g0.y.low, 0.0) << g0.y.range;
  EXPECT_GT(g0.y.high, 1.0 + 8 * 0.7 + 0.05);
  EXPECT_LT(g0.y.high, (1.0 + 8 * 0.7 + 0.05) * 1.1);
  // Figure 9: |ψ6| stops at 1 (a bar reaches 1.2), Z at 0 (a bar reaches −0.5); ν from the data.
  const ScriptPanel& order = panels[9].at(0);
  const ScriptPanel& contacts = panels[9].at(1);
  EXPECT_EQ(order.y.high, 1.0) << order.y.range;
  EXPECT_GE(order.y.low, 0.0) << order.y.range;
  EXPECT_EQ(contacts.y.low, 0.0) << contacts.y.range;
  EXPECT_GT(contacts.x.low, 0.25) << contacts.x.range;  // 0.3 and a margin, not 0
  EXPECT_LT(contacts.x.low, 0.3);
  EXPECT_LT(contacts.x.high, 0.8);
  // Figure 3: n_int from 0 at most.
  EXPECT_GE(panels[3].at(0).x.low, 0.0) << panels[3].at(0).x.range;
}

// One unit per axis pair: figure 4 draws ϑ in degrees and P(ϑ) per degree (its table keeps
// radians), and says so.
TEST(PlotScripts, FigureFourDrawsTheAngleAndItsDensityInOneUnit) {
  const sa::Study study = sa::make_study(awkward_campaign());
  const sa::Figure four = sa::figure4(study);
  ASSERT_TRUE(four.plot) << four.skipped;
  const sa::Gnuplot gnuplot{"gnuplot", "pngcairo", sa::PictureFormat::png};
  const std::string script = sa::plot_script(four, "figure4.png", gnuplot);
  const auto panels = script_panels(script);
  ASSERT_EQ(panels.size(), 3u);
  for (const ScriptPanel& p : panels) {
    EXPECT_NE(p.x.label.find("[deg]"), std::string::npos) << p.x.label;
    EXPECT_EQ(p.x.range, "[0:90]");
  }
  EXPECT_EQ(panels[2].y.label, "P(ϑ) [1/deg]");
  // The densities per degree: P(ϑ) per radian over 57.3, so the panel ends below 0.05.
  EXPECT_LT(panels[2].y.high, 0.05) << panels[2].y.range;
  EXPECT_GE(panels[2].y.low, 0.0);
  EXPECT_NE(script.find("ϑ in degrees and P(ϑ) per degree"), std::string::npos);
  const sa::Table& t = four.tables.at(0);
  EXPECT_EQ(t.columns().at(t.index("P_theta")).unit, "1/rad");
}
