// Figure 8 (physics.md §11.8): per torque sweep, σ̃_+ and −σ̃_− against −r with the direct fits
// (σ̃_+ = A_+ + B_+ r², σ̃_− = A_− r) and Kanatani's decomposition of the Φ̃ fit
// (σ̃_+ = A + (B/3) r², σ̃_− = (B/3) r), with the coefficient table.
#include "spinshear/analysis/kanatani.hpp"
#include "torque_sweeps.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

Figure figure8(const Study& study) {
  auto [f, found] = start_sweep_figure(study, 7);
  if (found.empty()) return f;
  Table t = sweep_table(study, f);
  t.column_with_error("sigma_plus_tilde", "1", "sigma_+ / (m gamma_dot^2)");
  t.column_with_error("minus_sigma_minus_tilde", "1", "-sigma_- / (m gamma_dot^2)");
  t.column_with_error("fit_sigma_plus", "1", "direct fit A_+ + B_+ r^2");
  t.column_with_error("fit_minus_sigma_minus", "1", "direct fit -A_- r");
  t.column_with_error("kanatani_sigma_plus", "1", "Kanatani A + (B/3) r^2 from the Phi~ fit");
  t.column_with_error("kanatani_minus_sigma_minus", "1", "Kanatani -(B/3) r from the Phi~ fit");
  t.notes = f.notes;

  Table c("figure8_coefficients",
          "coefficients of figure 8: direct fits and Kanatani's prediction from Phi~ = A + B r^2");
  key_columns(c, study, "realised area fraction (mean over the series)");
  c.column("points", "1", "sheared points fitted");
  c.column_with_error("A", "1", "Phi~ = A + B r^2");
  c.column_with_error("B", "1", "Phi~ = A + B r^2");
  c.column("Phi_chi2_dof", "1", "chi^2 per degree of freedom of the Phi~ fit");
  c.column_with_error("A_plus", "1", "direct fit sigma~_+ = A_+ + B_+ r^2");
  c.column_with_error("B_plus", "1", "direct fit sigma~_+ = A_+ + B_+ r^2");
  c.column("sigma_plus_chi2_dof", "1", "chi^2 per degree of freedom of the sigma~_+ fit");
  c.column_with_error("A_minus", "1", "direct fit sigma~_- = A_- r");
  c.column("sigma_minus_chi2_dof", "1", "chi^2 per degree of freedom of the sigma~_- fit");
  c.column_with_error("kanatani_A_plus", "1", "Kanatani's A_+ = A");
  c.column_with_error("kanatani_B_plus", "1", "Kanatani's B_+ = B/3");
  c.column_with_error("kanatani_A_minus", "1", "Kanatani's A_- = B/3");

  PlotSpec plot;
  plot.title =
      "Stresses of the torque sweeps: direct fits (solid) and Kanatani's decomposition "
      "of Φ̃ (dashed)";
  plot.columns = 2;
  for (const SeriesAnalysis* a : found) {
    if (!a->fit_note.empty()) t.notes.push_back(series_text(*a) + ": " + a->fit_note);
    if (!a->kanatani_note.empty()) t.notes.push_back(series_text(*a) + ": " + a->kanatani_note);
    const std::size_t first_row = t.rows().size();
    for (const RunPoint* p : a->sheared) {
      const Estimate r = p->bagnold("R");
      t.row();
      point_cells(t, *p);
      t.set("minus_r", negated(r))
          .set("sigma_plus_tilde", p->bagnold("sigma_plus"))
          .set("minus_sigma_minus_tilde", negated(p->bagnold("sigma_minus")));
      if (r.available()) {
        const double x = r.mean, x2 = x * x;
        if (a->sigma_plus)
          t.set("fit_sigma_plus", Estimate{a->sigma_plus->A + a->sigma_plus->B * x2,
                                           combination_error(a->sigma_plus->fit, {1.0, x2})});
        if (a->sigma_minus)
          t.set("fit_minus_sigma_minus",
                Estimate{-a->sigma_minus->slope * x, std::abs(x) * a->sigma_minus->slope_error});
        if (a->dissipation && a->kanatani) {  // Kanatani's theory: disks of one size
          const auto k = kanatani_decomposition(a->dissipation->A, a->dissipation->B, x);
          t.set("kanatani_sigma_plus",
                Estimate{k.sigma_plus, combination_error(a->dissipation->fit, {1.0, x2 / 3.0})})
              .set(
                  "kanatani_minus_sigma_minus",
                  Estimate{-k.sigma_minus, combination_error(a->dissipation->fit, {0.0, x / 3.0})});
        }
      }
      add_run_ids(t, *p);
    }
    key_cells(c.row(), a->nu_requested, a->nu, a->mu, a->state)
        .set("points", count_cell(a->sheared.size()));
    if (a->dissipation) {
      c.set("A", Estimate{a->dissipation->A, a->dissipation->A_error})
          .set("B", Estimate{a->dissipation->B, a->dissipation->B_error})
          .set("Phi_chi2_dof", a->dissipation->fit.reduced_chi_squared());
    }
    if (a->sigma_plus) {
      c.set("A_plus", Estimate{a->sigma_plus->A, a->sigma_plus->A_error})
          .set("B_plus", Estimate{a->sigma_plus->B, a->sigma_plus->B_error})
          .set("sigma_plus_chi2_dof", a->sigma_plus->fit.reduced_chi_squared());
    }
    if (a->sigma_minus) {
      c.set("A_minus", Estimate{a->sigma_minus->slope, a->sigma_minus->slope_error})
          .set("sigma_minus_chi2_dof", a->sigma_minus->fit.reduced_chi_squared());
    }
    if (a->kanatani) {
      c.set("kanatani_A_plus", Estimate{a->kanatani->A_plus, a->kanatani->A_plus_error})
          .set("kanatani_B_plus", Estimate{a->kanatani->B_plus, a->kanatani->B_plus_error})
          .set("kanatani_A_minus", Estimate{a->kanatani->A_minus, a->kanatani->A_minus_error});
    }
    for (const RunPoint* p : a->sheared) add_run_ids(c, *p);

    std::vector<std::size_t> rows;
    for (std::size_t r = first_row; r < t.rows().size(); ++r) rows.push_back(r);
    const auto [lo, hi] = minus_r_range(*a);
    const std::string x_label = "−r = −R/" + std::string(kGammaDot);
    PlotPanel plus, minus;
    plus.title = series_label(*a) + ": symmetric part";
    minus.title = series_label(*a) + ": antisymmetric part";
    plus.x.label = minus.x.label = x_label;
    plus.y.label = "σ̃_+ = σ_+/(m" + std::string(kGammaDot) + "²)";
    minus.y.label = "−σ̃_{−} = −σ_{−}/(m" + std::string(kGammaDot) + "²)";
    plus.y.lowest = 0.0;  // σ_+ > 0 under shear (physics.md §6)
    plus.curves.push_back({"simulation", CurveStyle::symbols, 1, 0, 1,
                           table_points(t, rows, "minus_r", "sigma_plus_tilde", "minus_r_err",
                                        "sigma_plus_tilde_err")});
    minus.curves.push_back({"simulation", CurveStyle::symbols, 2, 1, 1,
                            table_points(t, rows, "minus_r", "minus_sigma_minus_tilde",
                                         "minus_r_err", "minus_sigma_minus_tilde_err")});
    if (a->sigma_plus) {
      const auto& s = *a->sigma_plus;
      plus.curves.push_back({"direct fit A_+ + B_+ r²", CurveStyle::line, 1, 0, 1,
                             sampled([&](double x) { return s.A + s.B * x * x; }, lo, hi)});
    }
    if (a->sigma_minus) {
      const double slope = a->sigma_minus->slope;
      // −σ̃_− = −A_− r = A_− (−r)
      minus.curves.push_back({"direct fit −A_{−} r", CurveStyle::line, 2, 0, 1,
                              sampled([&](double x) { return slope * x; }, lo, hi)});
    }
    if (a->dissipation) {
      const double A = a->dissipation->A, B = a->dissipation->B;
      plus.curves.push_back({"Kanatani A + (B/3) r²", CurveStyle::line, 1, 0, 2,
                             sampled([&](double x) { return A + B / 3.0 * x * x; }, lo, hi)});
      minus.curves.push_back({"Kanatani −(B/3) r", CurveStyle::line, 2, 0, 2,
                              sampled([&](double x) { return B / 3.0 * x; }, lo, hi)});
    }
    plot.panels.push_back(std::move(plus));
    plot.panels.push_back(std::move(minus));
  }
  c.notes = t.notes;
  f.tables.push_back(std::move(t));
  f.tables.push_back(std::move(c));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
