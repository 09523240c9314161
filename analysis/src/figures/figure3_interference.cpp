// Figure 3 (physics.md §11.3): the distribution P(n_int) of the interference number (how many
// other disks touch a colliding pair during its collision), per (ν, μ) series at R = 0.
#include "figure_tools.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

Figure figure3(const Study& study) {
  const FigureDescription& d = figure_descriptions().at(2);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  Table t("figure3", f.title);
  key_columns(t, study, "realised area fraction (mean over the runs)");
  t.column("n_int", "1", "interference number");
  t.column("collisions", "1", "collisions with this n_int");
  t.column_with_error("P", "1", "probability of n_int (block error)");
  t.column("P_err_independent", "1", "binomial error sqrt(P (1 - P) / collisions)");
  PlotSpec plot;
  plot.title = "Interference number at R = 0";
  PlotPanel panel;
  panel.x.label = "n_{int} (other disks touching the pair during a collision)";
  panel.y.label = "P(n_{int})";
  panel.y.scale = AxisScale::log;
  panel.x.lowest = 0.0;  // a count
  int k = 0;
  for (const SeriesAnalysis& a : study.analyses) {
    std::vector<const RunCollisions*> collisions;
    std::vector<std::string> ids;
    double nu = 0.0;
    bool torqued_only = false;
    for (const RunPoint* p : a.points)
      for (const RunRecord* r : p->runs) {
        if (!r->collisions) continue;
        if (p->torqued()) {
          torqued_only = true;
          continue;
        }
        collisions.push_back(&*r->collisions);
        ids.push_back(r->run_id);
        nu += r->nu;
      }
    const auto dist = interference_distribution(collisions);
    if (dist.collisions == 0) {
      if (torqued_only)
        f.notes.push_back(series_text(a) +
                          " left out: its collisions were recorded only in runs with torque "
                          "(figure 3 is at R = 0, tau = 0)");
      continue;
    }
    nu /= static_cast<double>(collisions.size());
    const std::size_t first_row = t.rows().size();
    for (const InterferenceBin& bin : dist.bins)
      key_cells(t.row(), a.nu_requested, nu, a.mu, a.state)
          .set("n_int", bin.interference)
          .set("collisions", static_cast<std::int64_t>(bin.collisions))
          .set("P", Estimate{bin.probability, bin.probability_error})
          .set("P_err_independent", bin.probability_error_independent);
    add_run_ids(t, ids);
    t.notes.push_back(series_text(a) + ": errors: " + dist.error_method);
    std::vector<std::size_t> rows;
    for (std::size_t r = first_row; r < t.rows().size(); ++r)
      if (t.number(r, "collisions") > 0) rows.push_back(r);  // log axis: P = 0 is not drawn
    PlotCurve c;
    c.title = series_label(a);
    c.style = CurveStyle::symbols_joined;
    c.colour = ++k;
    c.symbol = k - 1;
    c.points = table_points(t, rows, "n_int", "P", "", "P_err");
    panel.curves.push_back(std::move(c));
  }
  if (t.rows().empty()) {
    f.skipped = skip_message(f.number, d.needs, series_inventory(study));
    f.notes.clear();
    return f;
  }
  t.notes.insert(t.notes.begin(), f.notes.begin(), f.notes.end());
  f.tables.push_back(std::move(t));
  plot.panels.push_back(std::move(panel));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
