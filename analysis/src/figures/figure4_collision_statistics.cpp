// Figure 4 (physics.md §11.4): per (ν, μ) series, the mean roughness β̄(ϑ), its spread Δβ(ϑ) and
// the impact-angle density P(ϑ), with the reference curves of §8 (Walton–Braun, cos ϑ, the spin
// model).
#include <numbers>

#include "figure_tools.hpp"
#include "spinshear/analysis/reference_curves.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

Figure figure4(const Study& study) {
  const FigureDescription& d = figure_descriptions().at(3);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  const double spin_ratio = study.options.spin_ratio;
  Table t("figure4", f.title);
  key_columns(t, study, "realised area fraction (mean over the series)");
  t.column("theta_lower", "rad", "lower edge of the impact-angle bin");
  t.column("theta_upper", "rad", "upper edge");
  t.column("theta", "rad", "bin centre");
  t.column("collisions", "1", "collisions with theta in the bin");
  t.column_with_error("P_theta", "1/rad", "impact-angle density P(theta) (block error)");
  t.column("beta_samples", "1", "collisions with beta defined (complete, xi_t != 0)");
  t.column_with_error("beta_mean", "1", "mean roughness beta(theta) in the bin (block error)");
  t.column("beta_std", "1", "Delta beta(theta): standard deviation of beta in the bin");
  t.column_with_error("beta_regression", "1",
                      "robust: -sum(xi_t' xi_t) / sum(xi_t^2) over the bin (block error)");
  t.column("beta_median", "1", "robust: median of beta in the bin (resolution 0.005)");
  t.column("error_blocks", "1", "jackknife units (run, time block) of the *_err columns");
  t.column("beta_walton_braun", "1",
           damped(study) ? "Walton-Braun beta(theta) at the bin centre, the series' e, beta0 = 0"
                         : "Walton-Braun beta(theta) at the bin centre, e = 1, beta0 = 0");
  t.column("P_no_spin", "1/rad", "cos(theta): random collisions without spin");
  t.column("P_spin_model", "1/rad", "spin model P(theta), sigma = " + significant(spin_ratio, 6));
  // The (μ, e) of the Walton–Braun reference curves, one per distinct pair of the series.
  std::vector<std::pair<double, double>> models;
  for (const SeriesAnalysis& a : study.analyses) {
    if (!a.angles) {
      f.notes.push_back(series_text(a) + " left out: no run of it recorded collisions");
      continue;
    }
    const std::pair<double, double> model{a.mu, a.restitution};
    if (std::find(models.begin(), models.end(), model) == models.end()) models.push_back(model);
    const WaltonBraunModel wb{a.mu, a.restitution, 0.0, 0.5};
    for (const ImpactAngleBin& bin : a.angles->bins) {
      key_cells(t.row(), a.nu_requested, a.nu, a.mu, a.state)
          .set("theta_lower", bin.theta_lower)
          .set("theta_upper", bin.theta_upper)
          .set("theta", bin.theta)
          .set("collisions", static_cast<std::int64_t>(bin.collisions))
          .set("P_theta", Estimate{bin.density, bin.density_error})
          .set("beta_samples", static_cast<std::int64_t>(bin.roughness_samples))
          .set("beta_mean", Estimate{bin.roughness_mean, bin.roughness_mean_error})
          .set("beta_std", bin.roughness_std)
          .set("beta_regression",
               Estimate{bin.roughness_regression, bin.roughness_regression_error})
          .set("beta_median", bin.roughness_median)
          .set("error_blocks", count_cell(a.angles->error_units))
          .set("beta_walton_braun", walton_braun_roughness(bin.theta, wb))
          .set("P_no_spin", impact_angle_density_without_spin(bin.theta))
          .set("P_spin_model",
               a.monodisperse ? spin_model_impact_angle_density(bin.theta, spin_ratio) : kNaN);
    }
    add_run_ids(t, a.collision_run_ids);
    if (!a.monodisperse)
      t.notes.push_back(series_text(a) +
                        ": P_spin_model not applicable: the spin model is for disks of one size");
    t.notes.push_back(series_text(a) + ": errors: " + a.angles->error_method);
    if (a.angles->undefined_angle > 0)
      t.notes.push_back(series_text(a) + ": " + std::to_string(a.angles->undefined_angle) +
                        " collision(s) with xi_n <= 0 have no theta and are left out");
  }
  if (t.rows().empty()) {
    f.skipped = skip_message(f.number, d.needs, series_inventory(study));
    f.notes.clear();
    return f;
  }
  t.notes.insert(t.notes.begin(), f.notes.begin(), f.notes.end());
  t.notes.push_back(std::string("reference curves: Walton-Braun with ") +
                    (damped(study) ? "the series' restitution e" : "e = 1") +
                    ", beta0 = 0, K = 1/2; P = cos(theta); spin model with sigma = " +
                    significant(spin_ratio, 6) +
                    " in the corrected form of physics.md §8 (cos^2 theta)");

  Table ref("figure4_reference", "reference curves of figure 4 on a fine theta grid");
  ref.column("mu", "1", "friction coefficient of the Walton-Braun curve");
  const bool with_restitution = damped(study);
  if (with_restitution) ref.column("restitution", "1", "restitution e of the Walton-Braun curve");
  ref.column("theta", "rad", "impact angle");
  ref.column("beta_walton_braun", "1",
             "-1 + (1 + 1/K) mu (1 + e) cot(theta) above theta0, beta0 below");
  ref.column("P_no_spin", "1/rad", "cos(theta)");
  ref.column("P_spin_model", "1/rad", "spin model P(theta), sigma = " + significant(spin_ratio, 6));
  const std::size_t n = std::max<std::size_t>(study.options.reference_points, 2);
  for (const auto& [mu, restitution] : models) {
    const WaltonBraunModel wb{mu, restitution, 0.0, 0.5};
    const double theta0 = walton_braun_sticking_angle(wb);
    std::vector<double> grid;
    for (std::size_t k = 0; k < n; ++k)
      grid.push_back(0.5 * std::numbers::pi * (static_cast<double>(k) + 0.5) /
                     static_cast<double>(n));
    grid.push_back(theta0);  // the kink of Walton-Braun's curve
    std::sort(grid.begin(), grid.end());
    for (double theta : grid) {
      if (!(theta > 0.0 && theta < 0.5 * std::numbers::pi)) continue;
      ref.row()
          .set("mu", mu)
          .set("theta", theta)
          .set("beta_walton_braun", walton_braun_roughness(theta, wb))
          .set("P_no_spin", impact_angle_density_without_spin(theta))
          .set("P_spin_model", spin_model_impact_angle_density(theta, spin_ratio));
      if (with_restitution) ref.set("restitution", restitution);
    }
  }
  ref.run_ids = t.run_ids;

  // The picture: ϑ in degrees and P(ϑ) per degree (one unit on both axes); β̄(ϑ) on
  // [−1.5, 1.5] with its error bars clipped to the panel (the first bins, where ξ_t → 0, have
  // huge ones), Δβ on a log axis.
  const double degrees = 180.0 / std::numbers::pi;
  auto per_degree = [&](std::vector<PlotPoint> points) {
    for (PlotPoint& p : points) p.y /= degrees, p.y_error /= degrees;
    return points;
  };
  PlotSpec plot;
  plot.title =
      "Collision statistics per series (all its torques pooled): β = −ξ̌_t/ξ_t, ϑ = "
      "atan(|ξ_t|/ξ_n)";
  plot.footnotes.push_back(
      "ϑ in degrees and P(ϑ) per degree (figure4.csv keeps the angle in radians and its density "
      "per radian)");
  plot.columns = 3;
  PlotPanel beta, spread, density;
  for (PlotPanel* p : {&beta, &spread, &density}) {
    p->x.label = "impact angle ϑ [deg]";
    p->x.min = 0.0;
    p->x.max = 90.0;
    p->x.tic_step = 15.0;
  }
  beta.title = "roughness: filled β̄(ϑ) (mean), open −Σξ̌_tξ_t/Σξ_t^2 (robust)";
  beta.y.label = "β̄(ϑ)";
  beta.y.min = -1.5;
  beta.y.max = 1.5;
  spread.title = "spread of β in a bin";
  spread.y.label = "Δβ(ϑ) (standard deviation)";
  spread.y.scale = AxisScale::log;
  density.title = "impact-angle density";
  density.y.label = "P(ϑ) [1/deg]";
  density.y.lowest = 0.0;
  int k = 0;
  for (const SeriesAnalysis& a : study.analyses) {
    if (!a.angles) continue;
    ++k;
    const auto rows = series_rows(t, a);
    const std::string label = series_label(a);
    beta.curves.push_back(
        {label, CurveStyle::symbols, k, k - 1, 1,
         table_points(t, rows, "theta", "beta_mean", "", "beta_mean_err", degrees)});
    // The robust regression estimate beside the mean: open symbols of the same colour.
    beta.curves.push_back(
        {"", CurveStyle::symbols_joined, k, k + 4, 1,
         table_points(t, rows, "theta", "beta_regression", "", "beta_regression_err", degrees)});
    spread.curves.push_back({label, CurveStyle::symbols_joined, k, k - 1, 1,
                             table_points(t, rows, "theta", "beta_std", "", "", degrees)});
    density.curves.push_back(
        {label, CurveStyle::symbols, k, k - 1, 1,
         per_degree(table_points(t, rows, "theta", "P_theta", "", "P_theta_err", degrees))});
  }
  int dash = 1;
  for (const auto& [mu, restitution] : models) {
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < ref.rows().size(); ++r)
      if (ref.number(r, "mu") == mu &&
          (!with_restitution || ref.number(r, "restitution") == restitution))
        rows.push_back(r);
    beta.curves.push_back(
        {"Walton–Braun, μ = " + significant(mu, 6) + restitution_text(restitution),
         CurveStyle::line, 0, 0, ++dash,
         table_points(ref, rows, "theta", "beta_walton_braun", "", "", degrees)});
    if (mu == models.front().first && restitution == models.front().second) {
      density.curves.push_back(
          {"cos ϑ (no spin)", CurveStyle::line, 0, 0, 2,
           per_degree(table_points(ref, rows, "theta", "P_no_spin", "", "", degrees))});
      density.curves.push_back(
          {"spin model, ς = " + significant(spin_ratio, 6), CurveStyle::line, 0, 0, 1,
           per_degree(table_points(ref, rows, "theta", "P_spin_model", "", "", degrees))});
    }
  }
  plot.panels = {std::move(beta), std::move(spread), std::move(density)};
  f.tables.push_back(std::move(t));
  f.tables.push_back(std::move(ref));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
