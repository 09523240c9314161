#pragma once
// Helpers shared by the figure descriptions (one file per figure in this folder): the key and
// point columns every table starts with, text for notes, and the step from table rows to the
// curves of a plot.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/plot_spec.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/parameters.hpp"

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

/// A state value as a table cell: a NaN (a parameter that does not apply) is the empty cell, as
/// Table::set stores it, so that a row and its series compare equal.
inline Cell state_cell(const schema::ParameterValue& v) {
  if (const auto* x = std::get_if<double>(&v)) return std::isfinite(*x) ? Cell{*x} : Cell{};
  if (const auto* n = std::get_if<std::uint64_t>(&v)) return static_cast<std::int64_t>(*n);
  if (const auto* b = std::get_if<bool>(&v)) return std::int64_t{*b ? 1 : 0};
  if (const auto* t = std::get_if<std::string>(&v)) return *t;
  return std::monostate{};
}

/// The registry's parameter of a runs column (null when none has it).
inline const schema::Parameter* parameter_of_column(std::string_view column) {
  for (const schema::Parameter* p : schema::state_parameters())
    if (p->column == column) return p;
  return nullptr;
}

/// ", e = 0.8": the restitution in a model's name, only when the contacts are damped (e ≠ 1).
inline std::string restitution_text(double restitution) {
  return restitution == 1.0 ? std::string() : ", e = " + significant(restitution, 6);
}
/// "nu = 0.7, mu = 0.3" and the named parameters (", e = 0.8"): how notes name a series.
inline std::string series_text(const SeriesAnalysis& a) {
  return series_name(a, false);
}
/// "ν = 0.7, μ = 0.3" and the named parameters (", e = 0.8"): how pictures name a series.
inline std::string series_label(const SeriesAnalysis& a) {
  return series_name(a, true);
}

/// Whether a run of the study has damped contacts (e ≠ 1).
inline bool damped(const Study& study) {
  return std::any_of(study.selected_runs.begin(), study.selected_runs.end(),
                     [](const RunRecord& r) { return r.restitution != 1.0; });
}

/// A column of a state parameter, by its runs column, with the registry's unit and help.
inline void state_column(Table& t, const std::string& column) {
  if (t.has_column(column)) return;
  const schema::Parameter* p = parameter_of_column(column);
  if (p == nullptr) return;
  const bool text = p->column_type == schema::ColumnType::text;
  t.column(column, text ? "-" : p->unit.empty() ? "1" : p->unit, p->help);
}

/// The key of every figure's rows: which series a row belongs to (ν, μ and the study's named
/// parameters, e.g. restitution when damped).
inline void key_columns(Table& t, const Study& study, const char* nu_description) {
  t.column("nu_requested", "1", "area fraction asked for");
  t.column("nu", "1", nu_description);
  t.column("mu", "1", "friction coefficient");
  for (const auto& column : study.named) state_column(t, column);
}

/// Sets the key cells; the state's values fill every state column the table has.
inline Table& key_cells(Table& t, double nu_requested, double nu, double mu, const State& state) {
  t.set("nu_requested", nu_requested).set("nu", nu).set("mu", mu);
  for (const auto& [column, value] : state)
    if (column != "nu_requested" && column != "mu" && t.has_column(column))
      t.set(column, state_cell(value));
  return t;
}

/// The parameter columns every point table starts with.
inline void point_columns(Table& t, const Study& study) {
  t.column("nu_requested", "1", "area fraction asked for (runs.nu_requested): the matching key");
  t.column("nu", "1", "realised area fraction N pi a^2 / L^2, mean over the replicas");
  t.column("mu", "1", "friction coefficient");
  for (const auto& column : study.named) state_column(t, column);
  t.column("gamma_dot", "1/t", "shear rate");
  t.column("tau_scaled", "1", "torque tau~ / gamma_dot^2");
  t.column("replicas", "1", "runs averaged into the row");
}

inline double tau_scaled_of(const RunPoint& p) {
  return p.sheared() ? p.tau / (p.gamma_dot * p.gamma_dot) : kNaN;
}

inline void point_cells(Table& t, const RunPoint& p) {
  key_cells(t, p.nu_requested, p.nu, p.mu, p.state)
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

/// The rows of a table that belong to one series (columns nu_requested, mu and the named state
/// columns the table has).
inline std::vector<std::size_t> series_rows(const Table& t, const SeriesAnalysis& a) {
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    bool same = t.number(r, "nu_requested") == a.nu_requested && t.number(r, "mu") == a.mu;
    for (const auto& column : a.named) {
      const auto it = a.state.find(column);
      if (same && it != a.state.end() && t.has_column(column))
        same = t.cell(r, column) == state_cell(it->second);
    }
    if (same) rows.push_back(r);
  }
  return rows;
}

/// The rows of one curve across ν and how its legend names it.
struct RowGroup {
  std::string label;  ///< "μ = 0.3, γ̇ = 0.001, e = 0.9"
  std::vector<std::size_t> rows;
};

/// Whether two rows of the same ν and μ differ in `column`: a state parameter that a study
/// varies with ν alone (a box chosen per density) is part of the abscissa, not a second curve.
inline bool varies_at_fixed_nu(const Table& t, const std::string& column) {
  const auto& rows = t.rows();
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (std::size_t b = a + 1; b < rows.size(); ++b)
      if (t.cell(a, "nu_requested") == t.cell(b, "nu_requested") &&
          t.cell(a, "mu") == t.cell(b, "mu") && t.cell(a, column) != t.cell(b, column))
        return true;
  return false;
}

/// The rows of a table grouped into curves across ν: one curve per value of μ, of the columns
/// `also` that differ between rows (e.g. "gamma_dot", "tau_scaled") and of the study's named
/// state columns that differ at one ν, so that no curve joins points of different states (a
/// state column that follows ν, like a box chosen per density, leaves the curve whole). Sorted
/// by those values; a legend names each column by its symbol.
inline std::vector<RowGroup> curves_across_nu(const Table& t, const Study& study,
                                              const std::vector<std::string>& also = {}) {
  std::vector<std::string> columns{"mu"};
  for (const auto& c : also) {
    bool differs = false;
    for (std::size_t r = 1; r < t.rows().size() && !differs; ++r)
      differs = t.cell(r, c) != t.cell(0, c);
    if (differs) columns.push_back(c);
  }
  for (const auto& c : study.named)
    if (t.has_column(c) && varies_at_fixed_nu(t, c)) columns.push_back(c);
  // A name without a symbol is words: gnuplot's enhanced text would subscript after '_'.
  auto symbol = [](const std::string& column) {
    std::string name = column;
    for (const schema::Parameter& p : schema::parameters())
      if (p.column == column) name = schema::symbol_of(p);
    if (std::all_of(name.begin(), name.end(),
                    [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }))
      std::replace(name.begin(), name.end(), '_', ' ');
    return name;
  };
  std::vector<std::pair<std::vector<Cell>, RowGroup>> groups;
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    std::vector<Cell> key;
    for (const auto& c : columns) {
      Cell cell = t.cell(r, c);
      if (const double* x = std::get_if<double>(&cell)) cell = schema::round_significant(*x, 9);
      key.push_back(cell);
    }
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == key; });
    if (it == groups.end()) {
      RowGroup g;
      for (std::size_t i = 0; i < columns.size(); ++i) {
        const Cell& cell = key[i];
        std::string value =
            std::holds_alternative<double>(cell) ? significant(std::get<double>(cell), 6)
            : std::holds_alternative<std::int64_t>(cell)
                ? std::to_string(std::get<std::int64_t>(cell))
            : std::holds_alternative<std::string>(cell) ? std::get<std::string>(cell)
                                                        : std::string("—");
        g.label += (i ? ", " : "") + symbol(columns[i]) + " = " + value;
      }
      groups.emplace_back(key, std::move(g));
      it = groups.end() - 1;
    }
    it->second.rows.push_back(r);
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<RowGroup> out;
  for (auto& g : groups) out.push_back(std::move(g.second));
  return out;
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
