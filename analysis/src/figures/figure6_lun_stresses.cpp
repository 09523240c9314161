// Figure 6 (physics.md §11.6): per (ν, μ) series, the measured σ̃_+^(c), σ̃_+^(k) and −σ̃_−
// against −r beside Lun's theory with β = β̄ (the collisions' mean roughness) and β = β_eff (the
// roughness that fits the stresses best).
#include <numbers>

#include "figure_tools.hpp"
#include "spinshear/analysis/theory.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

namespace {

std::optional<LunStresses> lun_or_note(const SeriesAnalysis& a, const RunPoint& p, double beta,
                                       const char* which, std::vector<std::string>& notes) {
  std::string why;
  try {
    auto s = lun_bagnold_stresses(p, beta, &why);
    if (!s)
      notes.push_back(series_text(a) + ", tau_scaled = " + significant(tau_scaled_of(p), 6) +
                      ": no theory with " + which + ": " + why);
    return s;
  } catch (const std::invalid_argument& error) {
    notes.push_back(series_text(a) + ": no theory with " + which + " = " + significant(beta, 6) +
                    ": " + error.what());
    return std::nullopt;
  }
}

// β̄ of one point's own collisions (NaN without).
double point_beta_bar(const RunPoint& p) {
  const auto collisions = p.collisions();
  if (collisions.empty()) return kNaN;
  return impact_angle_statistics(collisions).mean_roughness;
}

// Lun's theory as a smooth line over the measured −r: the inputs T̃_t, T̃_r, g0, ν (and β when
// it is per point) are each fitted by a least-squares line in −r over the series (points of
// several shear rates at nearly the same r would make an interpolation zigzag), and the theory
// is evaluated in Bagnold units (γ̇ = 1, R = r) on a fine grid.
struct TheoryLines {
  std::vector<PlotPoint> contact, kinetic, minus_sigma_minus;
};
TheoryLines theory_lines(const std::vector<const RunPoint*>& points,
                         const std::vector<double>& betas, double restitution) {
  std::vector<PlotPoint> T_t, T_r, g0, nu, beta;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const RunPoint& p = *points[k];
    const double x = -p.bagnold("R").mean;
    const double tt = p.bagnold("T_t").mean, tr = p.bagnold("T_r").mean, g = p.raw("g0").mean;
    if (!std::isfinite(x) || !std::isfinite(tt) || !std::isfinite(tr) || !std::isfinite(g) ||
        !std::isfinite(betas[k]))
      continue;
    T_t.push_back({x, tt});
    T_r.push_back({x, tr});
    g0.push_back({x, g});
    nu.push_back({x, p.nu});
    beta.push_back({x, betas[k]});
  }
  TheoryLines out;
  if (T_t.empty()) return out;
  for (auto* v : {&T_t, &T_r, &g0, &nu, &beta})
    std::sort(v->begin(), v->end(),
              [](const PlotPoint& a, const PlotPoint& b) { return a.x < b.x; });
  const auto [lo, hi] = x_extent(T_t);
  const auto identity = [](double x) { return x; };
  const auto fb = least_squares_line(beta, identity), fn = least_squares_line(nu, identity),
             fg = least_squares_line(g0, identity), ft = least_squares_line(T_t, identity),
             fr = least_squares_line(T_r, identity);
  auto line = [](const std::pair<double, double>& c, double x) { return c.first + c.second * x; };
  auto at = [&](double x) -> std::optional<LunStresses> {
    LunInputs in;
    in.e = restitution;  // the series' e (§2, §9)
    in.beta = line(fb, x);
    in.nu = line(fn, x);
    in.g0 = line(fg, x);
    in.T_t = line(ft, x);
    in.T_r = std::max(0.0, line(fr, x));
    in.rho = in.nu / std::numbers::pi;
    try {
      return lun_simple_shear_stresses(in, 1.0, -x);
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
  };
  const std::size_t n = lo < hi ? 101 : 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double x =
        n == 1 ? lo : lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(n - 1);
    if (const auto s = at(x)) {
      out.contact.push_back({x, s->sigma_plus_collisional});
      out.kinetic.push_back({x, s->sigma_plus_kinetic});
      out.minus_sigma_minus.push_back({x, -s->sigma_minus});
    }
  }
  return out;
}

}  // namespace

Figure figure6(const Study& study) {
  const FigureDescription& d = figure_descriptions().at(5);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  std::vector<const SeriesAnalysis*> found;
  for (const SeriesAnalysis& a : study.analyses) {
    if (!a.sheared.empty()) {
      found.push_back(&a);
    } else {
      f.notes.push_back(series_text(a) + " left out: no sheared run (figure 6 is against -r)");
    }
  }
  if (found.empty()) {
    f.skipped = skip_message(f.number, d.needs, series_inventory(study));
    f.notes.clear();
    return f;
  }
  const bool per_point = study.options.beta_bar_per_point;
  Table t("figure6", f.title);
  point_columns(t, study);
  t.column_with_error("minus_r", "1", "-r = -R / gamma_dot");
  t.column_with_error("sigma_plus_contact_tilde", "1", "contact part of sigma_+ / (m gamma_dot^2)");
  t.column_with_error("sigma_plus_kinetic_tilde", "1", "kinetic part of sigma_+ / (m gamma_dot^2)");
  t.column_with_error("minus_sigma_minus_tilde", "1", "-sigma_- / (m gamma_dot^2)");
  t.column("beta_bar", "1",
           per_point ? "roughness of the first theory: beta_bar of the point's own collisions"
                     : "roughness of the first theory: beta_bar of the (nu, mu) series");
  t.column("lun_sigma_plus_contact_beta_bar", "1",
           "Lun: X_c gamma_dot / 2 / (m gamma_dot^2) at beta_bar");
  t.column("lun_sigma_plus_kinetic_beta_bar", "1",
           "Lun: mu_k gamma_dot / (m gamma_dot^2) at beta_bar");
  t.column("lun_minus_sigma_minus_beta_bar", "1",
           "Lun: -sigma_- / (m gamma_dot^2) at the measured R, beta_bar");
  t.column("beta_eff", "1", "roughness of the second theory: beta_eff of the series");
  t.column("lun_sigma_plus_contact_beta_eff", "1", "Lun's sigma~_+^(c) at beta_eff");
  t.column("lun_sigma_plus_kinetic_beta_eff", "1", "Lun's sigma~_+^(k) at beta_eff");
  t.column("lun_minus_sigma_minus_beta_eff", "1", "Lun's -sigma~_- at beta_eff");

  PlotSpec plot;
  plot.title = "Stresses against Lun's theory: solid β = β̄" +
               std::string(per_point ? " (each point's own)" : "") + ", dashed β = β_{eff}";
  plot.columns = 2;
  for (const SeriesAnalysis* a : found) {
    const double series_beta_bar = a->angles ? a->angles->mean_roughness : kNaN;
    const double beta_eff = a->roughness ? a->roughness->beta_eff : kNaN;
    if (!a->angles)
      t.notes.push_back(series_text(*a) +
                        ": no collisions recorded, so no beta_bar and no theory with it");
    if (!a->roughness)
      t.notes.push_back(series_text(*a) + ": no beta_eff (" + a->roughness_note + ")");
    const std::size_t first_row = t.rows().size();
    std::vector<double> bars, effs;
    for (const RunPoint* p : a->sheared) {
      const double beta_bar = per_point ? point_beta_bar(*p) : series_beta_bar;
      bars.push_back(beta_bar);
      effs.push_back(beta_eff);
      t.row();
      point_cells(t, *p);
      t.set("minus_r", negated(p->bagnold("R")))
          .set("sigma_plus_contact_tilde", p->bagnold("sigma_plus_contact"))
          .set("sigma_plus_kinetic_tilde", p->bagnold("sigma_plus_kinetic"))
          .set("minus_sigma_minus_tilde", negated(p->bagnold("sigma_minus")))
          .set("beta_bar", beta_bar)
          .set("beta_eff", beta_eff);
      if (std::isfinite(beta_bar))
        if (const auto s = lun_or_note(*a, *p, beta_bar, "beta_bar", t.notes))
          t.set("lun_sigma_plus_contact_beta_bar", s->sigma_plus_collisional)
              .set("lun_sigma_plus_kinetic_beta_bar", s->sigma_plus_kinetic)
              .set("lun_minus_sigma_minus_beta_bar", -s->sigma_minus);
      if (std::isfinite(beta_eff))
        if (const auto s = lun_or_note(*a, *p, beta_eff, "beta_eff", t.notes))
          t.set("lun_sigma_plus_contact_beta_eff", s->sigma_plus_collisional)
              .set("lun_sigma_plus_kinetic_beta_eff", s->sigma_plus_kinetic)
              .set("lun_minus_sigma_minus_beta_eff", -s->sigma_minus);
      add_run_ids(t, *p);
    }
    std::vector<std::size_t> rows;
    for (std::size_t r = first_row; r < t.rows().size(); ++r) rows.push_back(r);
    // A panel against −r needs a sweep: a single point (the g0 sweep's series) is tabulated only.
    if (a->sheared.size() < 2) {
      t.notes.push_back(series_text(*a) + ": one sheared point, tabulated but not drawn");
      continue;
    }
    const TheoryLines with_bar = theory_lines(a->sheared, bars, a->restitution);
    const TheoryLines with_eff = theory_lines(a->sheared, effs, a->restitution);
    const std::string x_label = "−r = −R/" + std::string(kGammaDot);
    // σ̃_+ parts on a log axis (they span decades between dilute and dense series); −σ̃_− on a
    // linear one, so that its τ = 0 point (−σ̃_− ≈ 0) and its theory line are not lost.
    PlotPanel plus, minus;
    plus.title = series_label(*a) + ": symmetric shear stress";
    plus.x.label = minus.x.label = x_label;
    plus.y.label = "σ̃_+^{(c)}, σ̃_+^{(k)} = σ_+/(m" + std::string(kGammaDot) + "²)";
    plus.y.scale = AxisScale::log;
    minus.title = series_label(*a) + ": antisymmetric stress";
    minus.y.label = "−σ̃_{−} = −σ_{−}/(m" + std::string(kGammaDot) + "²)";
    plus.y.lowest = 0.0;  // both parts of σ_+ are positive under shear (physics.md §6)
    plus.curves.push_back({"σ̃_+^{(c)} (contact)", CurveStyle::symbols, 1, 0, 1,
                           table_points(t, rows, "minus_r", "sigma_plus_contact_tilde",
                                        "minus_r_err", "sigma_plus_contact_tilde_err")});
    plus.curves.push_back({"σ̃_+^{(k)} (kinetic)", CurveStyle::symbols, 2, 1, 1,
                           table_points(t, rows, "minus_r", "sigma_plus_kinetic_tilde",
                                        "minus_r_err", "sigma_plus_kinetic_tilde_err")});
    // Theory lines in the colour of their quantity; black legend entries say which β is which.
    plus.curves.push_back({"", CurveStyle::line, 1, 0, 1, with_bar.contact});
    plus.curves.push_back({"", CurveStyle::line, 1, 0, 2, with_eff.contact});
    plus.curves.push_back({"", CurveStyle::line, 2, 0, 1, with_bar.kinetic});
    plus.curves.push_back({"", CurveStyle::line, 2, 0, 2, with_eff.kinetic});
    plus.curves.push_back({"Lun, β = β̄", CurveStyle::line, 0, 0, 1, {}});
    plus.curves.push_back({"Lun, β = β_{eff}", CurveStyle::line, 0, 0, 2, {}});
    minus.curves.push_back({"−σ̃_{−} (simulation)", CurveStyle::symbols, 3, 2, 1,
                            table_points(t, rows, "minus_r", "minus_sigma_minus_tilde",
                                         "minus_r_err", "minus_sigma_minus_tilde_err")});
    minus.curves.push_back({"Lun, β = β̄", CurveStyle::line, 3, 0, 1, with_bar.minus_sigma_minus});
    minus.curves.push_back(
        {"Lun, β = β_{eff}", CurveStyle::line, 3, 0, 2, with_eff.minus_sigma_minus});
    plot.panels.push_back(std::move(plus));
    plot.panels.push_back(std::move(minus));
  }
  t.notes.insert(t.notes.begin(), f.notes.begin(), f.notes.end());
  t.notes.push_back(
      std::string("theory per point with that point's measured T_t, T_r, g0, nu, R and rho = "
                  "nu/pi, ") +
      (damped(study) ? "the run's restitution e (runs.restitution)" : "e = 1") +
      ", K = 1/2, d = 2 (physics.md §9; sigma_+^(c) = X_c gamma_dot / 2); the plotted "
      "lines take those inputs from least-squares lines in -r over the series");
  f.tables.push_back(std::move(t));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
