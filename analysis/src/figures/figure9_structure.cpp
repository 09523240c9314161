// Figure 9 (physics.md §11.9): the structure of the states against ν: the hexatic order |ψ6|
// (local mean, global, crystalline fraction) and the coordination number Z, so that one sees
// where a dense state has crystallised or banded.
#include "figure_tools.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

namespace {
// More curves than this and the key would cover the panels (gnuplot: "difficulty fitting plot
// titles into key").
constexpr std::size_t kLegibleCurves = 12;
}  // namespace

Figure figure9(const Study& study) {
  const FigureDescription& d = figure_descriptions().at(8);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  std::vector<const RunPoint*> found;
  std::size_t without = 0;
  for (const RunPoint& p : study.points) {
    if (p.raw("psi6_local").available()) {
      found.push_back(&p);
    } else {
      ++without;
    }
  }
  if (found.empty()) {
    f.skipped = skip_message(f.number, d.needs,
                             "no run with psi6_local among " + std::to_string(study.points.size()) +
                                 " point(s) (stored by an older spinshear)");
    return f;
  }
  if (without > 0)
    f.notes.push_back(std::to_string(without) +
                      " point(s) left out: stored without the hexatic order (an older spinshear)");
  Table t("figure9", f.title);
  point_columns(t, study);
  t.column_with_error("Z", "1", "coordination number 2 N_contacts / N");
  t.column_with_error("psi6_local", "1", "mean over the disks of |psi6|");
  t.column_with_error("psi6_global", "1", "|mean over the disks of psi6|");
  t.column_with_error("crystalline_fraction", "1", "fraction of disks with |psi6| > 0.7");
  for (const RunPoint* p : found) {
    t.row();
    point_cells(t, *p);
    t.set("Z", p->raw("Z"))
        .set("psi6_local", p->raw("psi6_local"))
        .set("psi6_global", p->raw("psi6_global"))
        .set("crystalline_fraction", p->raw("crystalline_fraction"));
    add_run_ids(t, *p);
  }
  t.notes = f.notes;
  t.notes.push_back(
      "psi6 over the neighbours closer than 2.8a, 1.4 (r_i + r_j) for disks of several sizes "
      "(physics.md §6, §12)");

  PlotSpec plot;
  plot.title = "Structure against the area fraction: hexatic order and coordination";
  plot.columns = 2;
  PlotPanel order, contacts;
  order.title = "hexatic order ψ_6 = ⟨exp(6iθ)⟩ over the bonds of a disk";
  order.x.label = contacts.x.label = "ν (area fraction)";
  order.y.label = "|ψ_6| (local mean, global), crystalline fraction";
  for (PlotPanel* p : {&order, &contacts}) {
    p->x.lowest = 0.0;
    p->x.highest = 1.0;
  }
  order.y.lowest = 0.0;  // |ψ6| and the crystalline fraction lie in [0, 1]
  order.y.highest = 1.0;
  contacts.y.lowest = 0.0;  // a count per disk
  contacts.title = "coordination number";
  contacts.y.label = "Z = 2 N_{contacts}/N";
  // The order panel's key: a symbol per quantity (in black), then a colour per state, so that it
  // stays short with many states.
  for (const auto& [name, symbol] :
       {std::pair{"⟨|ψ_6|⟩ (local mean)", 0}, std::pair{"crystalline fraction", 5},
        std::pair{"|⟨ψ_6⟩| (global)", 2}})
    order.curves.push_back({name, CurveStyle::symbols, 0, symbol, 1, {}, true});
  // The three quantities of one set of rows, in one colour; `title` names it in both keys.
  auto draw = [&](const std::string& title, int colour, const std::vector<std::size_t>& rows) {
    order.curves.push_back({title, CurveStyle::line, colour, 0, 1, {}});
    order.curves.push_back({"", CurveStyle::symbols, colour, 0, 1,
                            table_points(t, rows, "nu", "psi6_local", "", "psi6_local_err")});
    order.curves.push_back(
        {"", CurveStyle::symbols, colour, 5, 1,
         table_points(t, rows, "nu", "crystalline_fraction", "", "crystalline_fraction_err")});
    order.curves.push_back({"", CurveStyle::symbols, colour, 2, 1,
                            table_points(t, rows, "nu", "psi6_global", "", "psi6_global_err")});
    contacts.curves.push_back({"Z, " + title, CurveStyle::symbols, colour, 1, 1,
                               table_points(t, rows, "nu", "Z", "", "Z_err")});
  };
  // One curve per state and torque: runs of different τ̃/γ̇² (or e, ...) are never joined.
  const std::vector<RowGroup> curves = curves_across_nu(t, study, {"gamma_dot", "tau_scaled"});
  if (curves.size() <= kLegibleCurves) {
    int k = 0;
    for (const RowGroup& group : curves) draw(group.label, ++k, group.rows);
  } else {
    // A study of torque sweeps (the fast study has 42 states): a key per torque would cover the
    // panels. Each state's untorqued runs keep a colour and a key; the torqued runs of every
    // sweep are grey, one key, and figure9.csv names each.
    constexpr int kGrey = 7;  // the palette's grey (plots.cpp)
    std::vector<std::size_t> torqued;
    int k = 0;
    for (const RowGroup& group : curves_across_nu(t, study, {"gamma_dot"})) {
      std::vector<std::size_t> untorqued;
      for (std::size_t r : group.rows) {
        const Cell tau = t.cell(r, "tau_scaled");
        const double* x = std::get_if<double>(&tau);
        (x != nullptr && *x != 0.0 ? torqued : untorqued).push_back(r);
      }
      if (untorqued.empty()) continue;
      if (++k == kGrey) ++k;
      draw(group.label + ", τ̃ = 0", k, untorqued);
    }
    if (!torqued.empty()) draw("torqued (τ̃ ≠ 0), every sweep", kGrey, torqued);
    t.notes.push_back(std::to_string(curves.size()) +
                      " states and torques: the picture keys the untorqued runs per state and "
                      "draws the torqued ones in grey; this table names each");
  }
  plot.panels = {std::move(order), std::move(contacts)};
  f.tables.push_back(std::move(t));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
