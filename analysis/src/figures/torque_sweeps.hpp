#pragma once
// Figures 7 and 8 are drawn for every (ν, μ) series that holds a torque sweep: sheared points at
// two or more torques, so that Φ̃ and σ̃_± can be fitted against r.
#include "figure_tools.hpp"

namespace spinshear::analysis::figure_tools {

inline std::vector<const SeriesAnalysis*> torque_sweeps(const Study& study, Figure& f) {
  std::vector<const SeriesAnalysis*> found;
  for (const SeriesAnalysis& a : study.analyses) {
    const auto torques = distinct(a.sheared, [](const RunPoint* p) { return tau_scaled_of(*p); });
    if (torques.size() >= 2) {
      found.push_back(&a);
    } else if (a.sheared.empty()) {
      f.notes.push_back(series_text(a) + " left out: no sheared run");
    } else {
      f.notes.push_back(series_text(a) + " left out: sheared at one torque only (tau_scaled = " +
                        set_text(torques) + "), not a torque sweep");
    }
  }
  return found;
}

/// The start of figures 7 and 8: the figure of description `index` with the study's torque
/// sweeps, or skipped (saying what it needs) when there is none.
inline std::pair<Figure, std::vector<const SeriesAnalysis*>> start_sweep_figure(const Study& study,
                                                                                std::size_t index) {
  const FigureDescription& d = figure_descriptions().at(index);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  auto found = torque_sweeps(study, f);
  if (found.empty()) {
    f.skipped = skip_message(f.number, d.needs, series_inventory(study));
    f.notes.clear();
  }
  return {std::move(f), std::move(found)};
}

/// The table of a sweep figure: named after it, the points' columns, then −r.
inline Table sweep_table(const Study& study, const Figure& f) {
  Table t("figure" + std::to_string(f.number), f.title);
  point_columns(t, study);
  t.column_with_error("minus_r", "1", "-r = -R / gamma_dot");
  return t;
}

/// The range of −r over a series' sheared points.
inline std::pair<double, double> minus_r_range(const SeriesAnalysis& a) {
  return {-a.r_max(), -a.r_min()};
}

}  // namespace spinshear::analysis::figure_tools
