#pragma once
// What a picture shows, independent of how it is drawn: panels with their axes and curves, each
// curve its own data. A figure description (figures.hpp) builds one from its tables; plots.cpp
// renders any of them with gnuplot, without knowing which figure it draws.
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace spinshear::analysis {

/// One point of a curve; NaN errors are not drawn.
struct PlotPoint {
  double x = 0, y = 0;
  double x_error = std::numeric_limits<double>::quiet_NaN();
  double y_error = std::numeric_limits<double>::quiet_NaN();
};

enum class CurveStyle {
  symbols,         ///< measured values: a symbol with its error bars
  symbols_joined,  ///< measured values joined by a thin line (distributions)
  line,            ///< theory or fit: a smooth line
};

struct PlotCurve {
  std::string title;  ///< legend entry; empty for none
  CurveStyle style = CurveStyle::symbols;
  int colour = 1;  ///< index into the renderer's palette; 0 is black
  int symbol = 0;  ///< index into the renderer's symbols (symbols styles)
  int dash = 1;    ///< 1 solid, 2 dashed, 3 dotted, 4 dash-dot (lines)
  /// A line without points but with a title: a legend entry only.
  std::vector<PlotPoint> points;
  /// A symbol's legend entry alone (points empty): what a symbol means in a panel whose colours
  /// name the series (figure 9). A curve of symbols without points is otherwise not drawn.
  bool legend_only = false;
};

enum class AxisScale { linear, log };

struct PlotAxis {
  std::string label;  ///< defines its symbols, e.g. "−r = −R/γ̇"
  AxisScale scale = AxisScale::linear;
  /// The visible range; error bars are clipped to it. An end not given follows the data (every
  /// point and error bar drawn, and a margin), but never beyond the physical bounds below.
  std::optional<double> min, max;
  /// What the quantity can physically be (g0, Z, n_int, P ≥ 0; ν, |ψ6| ≤ 1): a range from the
  /// data stops there, so that no axis reaches impossible values.
  std::optional<double> lowest, highest;
  std::optional<double> tic_step;
};

struct PlotPanel {
  std::string title;
  PlotAxis x, y;
  std::vector<PlotCurve> curves;
};

struct PlotSpec {
  std::string title;        ///< over all panels
  std::size_t columns = 1;  ///< panels per row
  std::vector<PlotPanel> panels;
  std::vector<std::string> footnotes;  ///< short lines under the panels (e.g. a correction)
};

/// Samples f on n points over [lo, hi] (a theory line over the data's range).
template <class F>
std::vector<PlotPoint> sampled(F f, double lo, double hi, std::size_t n = 101) {
  std::vector<PlotPoint> out;
  if (!(std::isfinite(lo) && std::isfinite(hi)) || n < 2) return out;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(n - 1);
    const double y = f(x);
    if (std::isfinite(y)) out.push_back({x, y});
  }
  return out;
}

}  // namespace spinshear::analysis
