// Figure 2 (physics.md §11.2): the contact value g0 against ν at R = 0 with the low-density line,
// and p̃ and g0 against the distance |ν − ν_J| to jamming with the reference power laws.
#include <tuple>

#include "figure_tools.hpp"
#include "spinshear/analysis/theory.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

namespace {

// Geometric-mean prefactor c of y ≈ c x^k over the finite positive points.
double prefactor(const std::vector<PlotPoint>& points, double k) {
  double sum = 0.0;
  int n = 0;
  for (const PlotPoint& p : points)
    if (p.x > 0 && p.y > 0) {
      sum += std::log(p.y) - k * std::log(p.x);
      ++n;
    }
  return n > 0 ? std::exp(sum / n) : kNaN;
}

}  // namespace

Figure figure2(const Study& study) {
  const FigureDescription& d = figure_descriptions().at(1);
  Figure f;
  f.number = d.number;
  f.title = std::string(d.title);
  std::vector<const RunPoint*> untorqued;
  std::size_t torqued = 0;
  for (const RunPoint& p : study.points) {
    if (p.torqued()) {
      ++torqued;
      continue;
    }
    if (p.raw("g0").available() || (p.sheared() && p.bagnold("pressure").available()))
      untorqued.push_back(&p);
  }
  if (untorqued.empty()) {
    f.skipped = skip_message(f.number, d.needs, series_inventory(study));
    return f;
  }
  if (torqued > 0)
    f.notes.push_back(std::to_string(torqued) +
                      " point(s) with torque left out: g0 and p~ are compared at R = 0");
  std::sort(untorqued.begin(), untorqued.end(), [](const RunPoint* a, const RunPoint* b) {
    return std::tie(a->mu, a->gamma_dot, a->nu) < std::tie(b->mu, b->gamma_dot, b->nu);
  });

  Table g("figure2_g0", "g0 vs nu at R = 0 (tau = 0) with the low-density line");
  key_columns(g, study, "realised area fraction");
  g.column("gamma_dot", "1/t", "shear rate (0: unsheared equilibrium)");
  g.column("replicas", "1", "runs averaged into the row");
  g.column_with_error("g0", "1",
                      "contact value of g(r), its window following the contact peak (summaries)");
  g.column_with_error("g0_fit", "1", "the fixed-window fit over [2a, 2a + g0_fit_width]");
  g.column_with_error("g0_gr", "1",
                      "the fixed-window fit refitted from the pair_distribution table");
  g.column("g0_low_density", "1", "1 + nu (8/3 - 2 sqrt(3)/pi) at the realised nu");
  for (const RunPoint* p : untorqued) {
    key_cells(g.row(), p->nu_requested, p->nu, p->mu, p->state)
        .set("gamma_dot", p->gamma_dot)
        .set("replicas", count_cell(p->runs.size()))
        .set("g0", p->raw("g0"))
        .set("g0_fit", p->raw("g0_fit"))
        .set("g0_gr", p->g0_pair_distribution())
        .set("g0_low_density", p->monodisperse ? low_density_contact_value(p->nu) : kNaN);
    add_run_ids(g, *p);
  }
  g.notes.push_back(
      "g0_low_density = 1 + nu (8/3 - 2 sqrt(3)/pi): the corrected coefficient (physics.md §9; "
      "the seed paper prints 8/3 - sqrt(3)/pi), for elastic frictionless disks at equilibrium");

  PlotSpec plot;
  plot.title = "Contact value and the approach to jamming at R = 0";
  PlotPanel left;
  left.title = "contact value";
  left.x.label = "ν (area fraction)";
  left.y.label = "g_0 (contact value of g(r))";
  left.x.min = 0.0;
  left.y.lowest = 0.0;  // g0 ≥ 0; the range follows the data
  double nu_max = 0.0;
  int k = 0;
  for (const RowGroup& group : curves_across_nu(g, study, {"gamma_dot"})) {
    PlotCurve c;
    c.title = group.label;
    c.colour = ++k;
    c.symbol = k - 1;
    c.points = table_points(g, group.rows, "nu", "g0", "", "g0_err");
    for (const PlotPoint& p : c.points) nu_max = std::max(nu_max, p.x);
    if (!c.points.empty()) left.curves.push_back(std::move(c));
  }
  PlotCurve line;
  line.title = "1 + ν(8/3 − 2√3/π), low density (corrected)";
  line.style = CurveStyle::line;
  line.colour = 0;
  line.dash = 2;
  line.points =
      sampled([](double nu) { return low_density_contact_value(nu); }, 0.0, std::max(nu_max, 0.1));
  left.curves.push_back(std::move(line));
  left.x.max = std::min(0.95, 0.05 * std::ceil(20.0 * nu_max + 0.5));  // no point on the border
  plot.panels.push_back(std::move(left));
  f.tables.push_back(std::move(g));

  const double nu_j = study.options.nu_jamming;
  Table j("figure2_jamming", "p~ and g0 vs |nu - nu_J| at R = 0, nu_J = " + significant(nu_j, 6));
  key_columns(j, study, "realised area fraction");
  j.column("gamma_dot", "1/t", "shear rate");
  j.column("replicas", "1", "runs averaged into the row");
  j.column("delta_nu", "1", "|nu - nu_J| at the realised nu");
  j.column("side", "1", "-1 below nu_J, +1 above");
  j.column_with_error("p_tilde", "1", "pressure p / (m gamma_dot^2)");
  j.column_with_error("g0", "1", "contact value of g(r) (summaries)");
  j.column("delta_nu_pow_minus4", "1", "reference power law |nu - nu_J|^-4 (prefactor 1)");
  j.column("delta_nu_pow_plus4", "1", "reference power law |nu - nu_J|^4 (prefactor 1)");
  for (const RunPoint* p : untorqued) {
    if (!p->sheared()) continue;
    const double delta = std::abs(p->nu - nu_j);
    key_cells(j.row(), p->nu_requested, p->nu, p->mu, p->state)
        .set("gamma_dot", p->gamma_dot)
        .set("replicas", count_cell(p->runs.size()))
        .set("delta_nu", delta)
        .set("side", std::int64_t{p->nu < nu_j ? -1 : 1})
        .set("p_tilde", p->bagnold("pressure"))
        .set("g0", p->raw("g0"))
        .set("delta_nu_pow_minus4", delta > 0 ? std::pow(delta, -4.0) : kNaN)
        .set("delta_nu_pow_plus4", std::pow(delta, 4.0));
    add_run_ids(j, *p);
  }
  if (j.rows().empty()) {
    f.notes.push_back(
        "no sheared run without torque: the p~ vs |nu - nu_J| panel is missing (it needs "
        "sheared runs at tau = 0)");
    f.plot = std::move(plot);
    return f;
  }
  PlotPanel right;
  right.title = "approach to jamming, ν_J = " + significant(nu_j, 6);
  right.x.label = "|ν − ν_J|";
  right.y.label = "p̃ = p/(m" + std::string(kGammaDot) + "²)  and  g_0";
  right.x.scale = right.y.scale = AxisScale::log;
  std::vector<PlotPoint> all_below, all_above;
  for (const int side : {-1, 1}) {
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < j.rows().size(); ++r)
      if (j.number(r, "side") == side) rows.push_back(r);
    if (rows.empty()) continue;
    const std::string where = side < 0 ? "ν < ν_J" : "ν > ν_J";
    PlotCurve p;
    p.title = "p̃, " + where;
    p.colour = 1;
    p.symbol = side < 0 ? 0 : 5;
    p.points = table_points(j, rows, "delta_nu", "p_tilde", "", "p_tilde_err");
    (side < 0 ? all_below : all_above) = p.points;
    PlotCurve g0;
    g0.title = "g_0, " + where;
    g0.colour = 2;
    g0.symbol = side < 0 ? 1 : 6;
    g0.points = table_points(j, rows, "delta_nu", "g0", "", "g0_err");
    right.curves.push_back(std::move(p));
    right.curves.push_back(std::move(g0));
  }
  // The reference lines go through the geometric mean of p̃ on their side of ν_J: |δν|^-4 below,
  // |δν|^4 above, each over its side's range of |δν|.
  for (const int side : {-1, 1}) {
    const auto& points = side < 0 ? all_below : all_above;
    const double power = side < 0 ? -4.0 : 4.0;
    const double c = prefactor(points, power);
    const auto [lo, hi] = x_extent(points);
    if (!std::isfinite(c) || !(lo > 0)) continue;
    PlotCurve ref;
    ref.title = side < 0 ? "∝ |ν − ν_J|^{-4}" : "∝ |ν − ν_J|^{4}";
    ref.style = CurveStyle::line;
    ref.colour = 0;
    ref.dash = side < 0 ? 2 : 4;
    const double a = std::log(lo), b = std::log(hi > lo ? hi : lo * 1.5);
    ref.points = sampled([&](double u) { return c * std::pow(std::exp(u), power); }, a, b, 41);
    for (PlotPoint& q : ref.points) q.x = std::exp(q.x);
    right.curves.push_back(std::move(ref));
  }
  plot.columns = 2;
  plot.panels.push_back(std::move(right));
  f.tables.push_back(std::move(j));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
