#pragma once
// Helpers shared by the figure descriptions (one file per figure in this folder): the key and
// point columns every table starts with, text for notes, and the step from table rows to the
// curves of a plot.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/plot_spec.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::analysis::figure_tools {

using schema::significant;  // numbers in titles, messages and comment lines

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

inline std::string set_text(const std::vector<double>& values) {
  std::vector<std::string> items;
  for (double v : values) items.push_back(significant(v, 6));
  std::string out = "{";  // appended, not "{" + …: GCC 12 warns falsely (-Wrestrict) on that
  out += join(items, ", ");
  out += "}";
  return out;
}

inline Cell count_cell(std::size_t n) {
  return static_cast<std::int64_t>(n);
}

inline void add_run_ids(Table& table, const std::vector<std::string>& ids) {
  for (const auto& id : ids)
    if (std::find(table.run_ids.begin(), table.run_ids.end(), id) == table.run_ids.end())
      table.run_ids.push_back(id);
}

inline void add_run_ids(Table& table, const RunPoint& point) {
  add_run_ids(table, point.run_ids());
}

/// ", e = 0.8": the restitution in a series' name, only when the contacts are damped (e ≠ 1), so
/// the notes and labels of undamped data read as before.
inline std::string restitution_text(double restitution) {
  return restitution == 1.0 ? std::string() : ", e = " + significant(restitution, 6);
}
/// ", hertz, spring 0.2857, bidisperse,ratio=1.4,fraction=0.5": the contact laws and sizes
/// in a series' name, only when they are not the seed's (RunRecord::model).
inline std::string model_text(const std::string& model) {
  return model.empty() ? std::string() : ", " + model;
}
/// "nu = 0.7, mu = 0.3" (", e = 0.8" when damped, the model when not the seed's): how notes
/// name a series.
inline std::string series_text(double nu_requested, double mu, double restitution = 1.0,
                               const std::string& model = "") {
  return "nu = " + significant(nu_requested, 6) + ", mu = " + significant(mu, 6) +
         restitution_text(restitution) + model_text(model);
}
inline std::string series_text(const SeriesAnalysis& a) {
  return series_text(a.nu_requested, a.mu, a.restitution, a.model);
}
/// "ν = 0.7, μ = 0.3" (", e = 0.8" when damped, the model when not the seed's): how pictures
/// name a series.
inline std::string series_label(double nu_requested, double mu, double restitution = 1.0,
                                const std::string& model = "") {
  return "ν = " + significant(nu_requested, 6) + ", μ = " + significant(mu, 6) +
         restitution_text(restitution) + model_text(model);
}

/// Whether a run of the study has other contact laws or sizes than the seed's: only then do
/// the tables carry a model column.
inline bool modelled(const Study& study) {
  return std::any_of(study.selected_runs.begin(), study.selected_runs.end(),
                     [](const RunRecord& r) { return !r.model().empty(); });
}

/// Whether a run of the study has damped contacts (e ≠ 1): only then do the tables carry a
/// restitution column, so the tables of undamped data stay as they were.
inline bool damped(const Study& study) {
  return std::any_of(study.selected_runs.begin(), study.selected_runs.end(),
                     [](const RunRecord& r) { return r.restitution != 1.0; });
}

/// The key of every figure's rows: which (ν, μ, e) a row belongs to (e only when damped).
inline void key_columns(Table& t, const Study& study, const char* nu_description) {
  t.column("nu_requested", "1", "area fraction asked for");
  t.column("nu", "1", nu_description);
  t.column("mu", "1", "friction coefficient");
  if (damped(study)) t.column("restitution", "1", "normal restitution coefficient e");
  if (modelled(study))
    t.column("model", "text", "contact laws and disk sizes beside the seed's (physics.md §12)");
}

inline Table& key_cells(Table& t, double nu_requested, double nu, double mu, double restitution,
                        const std::string& model = "") {
  t.set("nu_requested", nu_requested).set("nu", nu).set("mu", mu);
  if (t.has_column("restitution")) t.set("restitution", restitution);
  if (t.has_column("model")) t.set("model", model);
  return t;
}

/// The parameter columns every point table starts with.
inline void point_columns(Table& t, const Study& study) {
  t.column("nu_requested", "1", "area fraction asked for (runs.nu_requested): the matching key");
  t.column("nu", "1", "realised area fraction N pi a^2 / L^2, mean over the replicas");
  t.column("mu", "1", "friction coefficient");
  if (damped(study)) t.column("restitution", "1", "normal restitution coefficient e");
  if (modelled(study))
    t.column("model", "text", "contact laws and disk sizes beside the seed's (physics.md §12)");
  t.column("gamma_dot", "1/t", "shear rate");
  t.column("tau_scaled", "1", "torque tau~ / gamma_dot^2");
  t.column("replicas", "1", "runs averaged into the row");
}

inline double tau_scaled_of(const RunPoint& p) {
  return p.sheared() ? p.tau / (p.gamma_dot * p.gamma_dot) : kNaN;
}

inline void point_cells(Table& t, const RunPoint& p) {
  key_cells(t, p.nu_requested, p.nu, p.mu, p.restitution, p.model)
      .set("gamma_dot", p.gamma_dot)
      .set("tau_scaled", tau_scaled_of(p))
      .set("replicas", count_cell(p.runs.size()));
}

inline Estimate negated(Estimate e) {
  e.mean = -e.mean;
  return e;
}

/// Standard error of a linear combination c·θ of fitted coefficients.
inline double combination_error(const LinearFit& fit, const std::vector<double>& c) {
  double variance = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = 0; j < c.size(); ++j) variance += c[i] * c[j] * fit.covariance_at(i, j);
  return std::sqrt(std::max(0.0, variance));
}

/// The distinct values of `value(x)` over `items`, sorted (equal within `tolerance`).
template <class Items, class Value>
std::vector<double> distinct(const Items& items, Value value, double tolerance = 1e-12) {
  std::vector<double> out;
  for (const auto& item : items) {
    const double v = value(item);
    if (!std::isfinite(v)) continue;
    if (std::none_of(out.begin(), out.end(),
                     [&](double x) { return std::abs(x - v) <= tolerance; }))
      out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The skip message of a figure: what it needs (its description) and what the data holds.
inline std::string skip_message(int number, std::string_view needs, const std::string& found) {
  return "figure " + std::to_string(number) + " needs " + std::string(needs) + "; found " + found;
}

/// What the data holds, for skip messages: "nu = 0.5, mu = 0.3 (2 points); nu = ..." or "no run".
inline std::string series_inventory(const Study& study) {
  std::vector<std::string> items;
  for (const SeriesAnalysis& a : study.analyses)
    items.push_back(series_text(a) + " (" + std::to_string(a.sheared.size()) + " sheared of " +
                    std::to_string(a.points.size()) + " points)");
  return items.empty() ? std::string("no run") : join(items, "; ");
}

/// Curve points from table rows: (x, y) with optional error columns; rows without a finite x or
/// y are left out. Sorted by x.
inline std::vector<PlotPoint> table_points(const Table& t, const std::vector<std::size_t>& rows,
                                           const std::string& x, const std::string& y,
                                           const std::string& x_error = "",
                                           const std::string& y_error = "", double x_scale = 1.0) {
  std::vector<PlotPoint> out;
  for (std::size_t r : rows) {
    PlotPoint p{t.number(r, x) * x_scale, t.number(r, y)};
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    if (!x_error.empty()) p.x_error = t.number(r, x_error) * x_scale;
    if (!y_error.empty()) p.y_error = t.number(r, y_error);
    out.push_back(p);
  }
  std::sort(out.begin(), out.end(),
            [](const PlotPoint& a, const PlotPoint& b) { return a.x < b.x; });
  return out;
}

/// The rows of a table that belong to one series (columns nu_requested, mu and, when the table
/// has it, restitution).
inline std::vector<std::size_t> series_rows(const Table& t, const SeriesAnalysis& a) {
  const bool damped = t.has_column("restitution");
  const bool modelled = t.has_column("model");
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < t.rows().size(); ++r)
    if (t.number(r, "nu_requested") == a.nu_requested && t.number(r, "mu") == a.mu &&
        (!damped || t.number(r, "restitution") == a.restitution) &&
        (!modelled || t.text(r, "model") == a.model))
      rows.push_back(r);
  return rows;
}

/// Least-squares line y ≈ c0 + c1 u(x) through the points (a smooth stand-in for a measured
/// input between points of several shear rates, where interpolation would zigzag); a constant
/// when the u(x) do not differ. NaN, NaN without points.
template <class U>
std::pair<double, double> least_squares_line(const std::vector<PlotPoint>& points, U u) {
  double n = 0, su = 0, sy = 0, suu = 0, suy = 0;
  for (const PlotPoint& p : points) {
    const double x = u(p.x);
    n += 1;
    su += x;
    sy += p.y;
    suu += x * x;
    suy += x * p.y;
  }
  if (n == 0) return {kNaN, kNaN};
  const double d = n * suu - su * su;
  if (!(std::abs(d) > 1e-12 * (n * suu + 1e-300))) return {sy / n, 0.0};
  const double c1 = (n * suy - su * sy) / d;
  return {(sy - c1 * su) / n, c1};
}

/// Smallest and largest x of a set of curves' points (NaN, NaN when none).
inline std::pair<double, double> x_extent(const std::vector<PlotPoint>& points) {
  double lo = kNaN, hi = kNaN;
  for (const PlotPoint& p : points) {
    if (!(p.x >= lo)) lo = p.x;
    if (!(p.x <= hi)) hi = p.x;
  }
  return {lo, hi};
}

inline const char* kGammaDot = "γ̇";

}  // namespace spinshear::analysis::figure_tools
