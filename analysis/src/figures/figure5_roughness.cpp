// Figure 5 (physics.md §11.5): per (ν, μ) series, the mean roughness β̄ of the recorded
// collisions beside the effective roughness β_eff that makes Lun's theory fit the measured
// stresses.
#include <tuple>

#include "figure_tools.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

namespace {

const char* status_name(EffectiveRoughnessStatus s) {
  switch (s) {
    case EffectiveRoughnessStatus::interior_minimum:
      return "interior";
    case EffectiveRoughnessStatus::minimum_at_lower_bound:
      return "lower_bound";
    case EffectiveRoughnessStatus::minimum_at_upper_bound:
      return "upper_bound";
    case EffectiveRoughnessStatus::no_curvature:
      return "no_curvature";
  }
  return "unknown";
}

}  // namespace

Figure figure5(const Study& study) {
  const FigureDescription& d = figure_descriptions().at(4);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  Table t("figure5", f.title);
  key_columns(t, study, "realised area fraction (mean over the series)");
  t.column("points", "1", "parameter points of the series (replicas averaged)");
  t.column("collisions", "1", "collisions pooled for beta_bar");
  t.column_with_error("beta_bar", "1", "integral of beta(theta) P(theta) dtheta (block error)");
  t.column("beta_bar_err_independent", "1",
           "beta_bar's error with collisions taken as independent (within and between bins)");
  t.column_with_error("beta_bar_weighted", "1",
                      "robust: -sum(xi_t' xi_t) / sum(xi_t^2), the xi_t^2-weighted mean of beta");
  t.column("error_blocks", "1", "jackknife units (run, time block) of the beta_bar errors");
  t.column_with_error("beta_eff", "1",
                      "argmin over [-1, 1] of C(beta) (physics.md §9); error propagated from "
                      "the inputs' block errors (parametric bootstrap, 200 refits), empty at a "
                      "bound");
  t.column("beta_eff_at_bound", "1",
           "1: the minimum of C lies on beta = -1 or +1, so beta_eff is the end of the range, "
           "not an estimate (Lun's theory would need beta outside [-1, 1]); 0: inside");
  t.column("delta_beta", "1",
           "misfit width sqrt(C_min / alpha): C(beta_eff +- delta_beta) = 2 C_min; not an "
           "error bar; empty for a single term");
  t.column("C_min", "1", "C(beta_eff)");
  t.column("sigma_plus_terms", "1", "sheared points in the sigma_+ term of C");
  t.column("sigma_minus_terms", "1", "sheared points with torque in the sigma_- term of C");
  t.column("beta_eff_status", "-", "interior, lower_bound, upper_bound or no_curvature");
  for (const SeriesAnalysis& a : study.analyses) {
    if (!a.angles && !a.roughness) {
      f.notes.push_back(series_text(a) + " left out: no collisions recorded (for beta_bar) and " +
                        "no beta_eff (" + a.roughness_note + ")");
      continue;
    }
    key_cells(t.row(), a.nu_requested, a.nu, a.mu, a.state)
        .set("points", count_cell(a.points.size()));
    if (a.angles) {
      t.set("collisions", static_cast<std::int64_t>(a.angles->collisions))
          .set("beta_bar", Estimate{a.angles->mean_roughness, a.angles->mean_roughness_error})
          .set("beta_bar_err_independent", a.angles->mean_roughness_error_independent)
          .set("beta_bar_weighted",
               Estimate{a.angles->weighted_roughness, a.angles->weighted_roughness_error})
          .set("error_blocks", count_cell(a.angles->error_units));
      add_run_ids(t, a.collision_run_ids);
    }
    if (a.roughness) {
      const EffectiveRoughness& e = *a.roughness;
      t.set("beta_eff", Estimate{e.beta_eff, e.beta_eff_error})
          .set("delta_beta", e.delta_beta)
          .set("C_min", e.C_min)
          .set("sigma_plus_terms", count_cell(e.runs_used))
          .set("sigma_minus_terms", count_cell(e.sigma_minus_terms))
          .set("beta_eff_status", std::string(status_name(e.status)))
          .set("beta_eff_at_bound", std::int64_t{e.at_bound() ? 1 : 0});
      for (const RunPoint* p : a.sheared) add_run_ids(t, *p);
      if (!e.message.empty()) t.notes.push_back(series_text(a) + ": beta_eff: " + e.message);
    } else {
      t.notes.push_back(series_text(a) + ": no beta_eff: " + a.roughness_note);
    }
  }
  if (t.rows().empty()) {
    f.skipped = skip_message(f.number, d.needs, series_inventory(study));
    f.notes.clear();
    return f;
  }
  t.notes.insert(t.notes.begin(), f.notes.begin(), f.notes.end());

  PlotSpec plot;
  plot.title =
      "Roughness per series (its torques pooled): β̄ and β̄_w of the collisions, β_{eff} of the "
      "stresses";
  PlotPanel panel;
  panel.x.label = "ν (area fraction)";
  panel.x.lowest = 0.0;
  panel.x.highest = 1.0;
  panel.y.label = "roughness β = −ξ̌_t/ξ_t  (−1 smooth, +1 perfectly rough)";
  // β_eff lies in [−1, 1]; the error bar of a loosely constrained series may reach beyond it.
  panel.y.min = -1.2;
  panel.y.max = 1.2;
  int k = 0;
  bool any_at_bound = false;
  for (const RowGroup& group : curves_across_nu(t, study)) {
    ++k;
    const std::vector<std::size_t>& rows = group.rows;
    const std::string& m = group.label;
    panel.curves.push_back({"β̄, " + m, CurveStyle::symbols, k, 0, 1,
                            table_points(t, rows, "nu", "beta_bar", "", "beta_bar_err")});
    auto weighted = table_points(t, rows, "nu", "beta_bar_weighted", "", "beta_bar_weighted_err");
    for (PlotPoint& p : weighted) p.x -= 0.004;  // side by side with β̄
    panel.curves.push_back(
        {"β̄_w (ξ_t^2-weighted), " + m, CurveStyle::symbols, k, 2, 1, std::move(weighted)});
    // β_eff inside the range with its error; on a bound as an open triangle pointing out of the
    // range, without an error bar: there it is the end of the range, not an estimate.
    std::vector<std::size_t> inside, on_upper, on_lower;
    for (std::size_t r : rows) {
      if (t.number(r, "beta_eff_at_bound") != 1.0)
        inside.push_back(r);
      else
        (t.number(r, "beta_eff") > 0.0 ? on_upper : on_lower).push_back(r);
    }
    auto eff = table_points(t, inside, "nu", "beta_eff", "", "beta_eff_err");
    for (PlotPoint& p : eff) p.x += 0.004;
    panel.curves.push_back(
        {"β_{eff} (stresses), " + m, CurveStyle::symbols, k, 5, 2, std::move(eff)});
    for (const auto& [bound_rows, sign, symbol] :
         {std::tuple{on_upper, "+1", 7}, std::tuple{on_lower, "−1", 8}}) {
      if (bound_rows.empty()) continue;
      auto pinned = table_points(t, bound_rows, "nu", "beta_eff");
      for (PlotPoint& p : pinned) p.x += 0.004;
      panel.curves.push_back(
          {"β_{eff} at the bound " + std::string(sign) + " of the fit (no estimate), " + m,
           CurveStyle::symbols, k, symbol, 2, std::move(pinned)});
      any_at_bound = true;
    }
  }
  plot.footnotes.push_back(
      // No combining mark (β̄) here: gnuplot draws those of a second title line in the first.
      "values outside [−1.2, 1.2] (the Cauchy tail of β's plain mean) are off the panel: see "
      "figure5.csv");
  if (any_at_bound)
    plot.footnotes.push_back(
        "open triangles: β_{eff} pinned on a bound of the fit, Lun's theory needs β outside "
        "[−1, 1] (no error bar)");
  plot.panels.push_back(std::move(panel));
  f.tables.push_back(std::move(t));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
