// Figure 1 (physics.md §11.1): the Bagnold collapse. σ̃_± against r for every (ν, μ) series that
// was sheared at two or more rates, one symbol per γ̇: if the flow is in the Bagnold regime the
// rates fall on one curve.
#include "figure_tools.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

Figure figure1(const Study& study) {
  const FigureDescription& d = figure_descriptions().at(0);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  std::vector<const SeriesAnalysis*> found;
  for (const SeriesAnalysis& a : study.analyses) {
    if (a.sheared.empty()) continue;
    const auto rates = distinct(a.sheared, [](const RunPoint* p) { return p->gamma_dot; });
    if (rates.size() >= 2) {
      found.push_back(&a);
    } else {
      f.notes.push_back(series_text(a) + " left out: sheared at one rate only (gamma_dot = " +
                        set_text(rates) + "), so there is no collapse to show");
    }
  }
  if (found.empty()) {
    f.skipped = skip_message(f.number, d.needs, series_inventory(study));
    f.notes.clear();
    return f;
  }
  Table t("figure1", f.title);
  point_columns(t, study);
  t.column_with_error("r", "1", "spin mismatch r = R / gamma_dot");
  t.column_with_error("sigma_plus_tilde", "1", "sigma_+ / (m gamma_dot^2)");
  t.column_with_error("sigma_minus_tilde", "1", "sigma_- / (m gamma_dot^2)");
  PlotSpec plot;
  plot.title = "Bagnold collapse: stresses in units of m" + std::string(kGammaDot) +
               "² against the spin mismatch";
  plot.columns = 2;
  for (const SeriesAnalysis* a : found) {
    const std::size_t first_row = t.rows().size();
    for (const RunPoint* p : a->sheared) {
      t.row();
      point_cells(t, *p);
      t.set("r", p->bagnold("R"))
          .set("sigma_plus_tilde", p->bagnold("sigma_plus"))
          .set("sigma_minus_tilde", p->bagnold("sigma_minus"));
      add_run_ids(t, *p);
    }
    const auto rates = distinct(a->sheared, [](const RunPoint* p) { return p->gamma_dot; });
    for (const char* q : {"sigma_plus_tilde", "sigma_minus_tilde"}) {
      const bool plus = q[6] == 'p';
      PlotPanel panel;
      panel.title = series_label(*a);
      panel.x.label = "r = R/" + std::string(kGammaDot) + "  (R = " + kGammaDot + "/2 + ⟨ω⟩)";
      panel.y.label = std::string(plus ? "σ̃_+ = σ_+" : "σ̃_{−} = σ_{−}") + "/(m" + kGammaDot + "²)";
      if (plus) panel.y.lowest = 0.0;  // σ_+ > 0 under shear (physics.md §6)
      int k = 0;
      for (double rate : rates) {
        std::vector<std::size_t> rows;
        for (std::size_t r = first_row; r < t.rows().size(); ++r)
          if (std::abs(t.number(r, "gamma_dot") - rate) <= 1e-12) rows.push_back(r);
        PlotCurve c;
        c.title = std::string(kGammaDot) + " = " + significant(rate, 6);
        c.colour = ++k;
        c.symbol = k - 1;
        c.points = table_points(t, rows, "r", q, "r_err", std::string(q) + "_err");
        panel.curves.push_back(std::move(c));
      }
      plot.panels.push_back(std::move(panel));
    }
  }
  t.notes = f.notes;
  f.tables.push_back(std::move(t));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
