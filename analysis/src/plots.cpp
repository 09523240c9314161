#include "spinshear/analysis/plots.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/output_file.hpp"

namespace spinshear::analysis {

namespace fs = std::filesystem;
using schema::significant;

namespace {

std::string quoted_for_shell(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A control character (a line break, an escape) in a title or a path would end the gnuplot
// command and start another: it becomes a space.
char printable(char c) {
  return static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
}

// A gnuplot single-quoted string ('' is a literal quote).
std::string gp_string(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, printable(c));
  return out + "'";
}

// A gnuplot double-quoted string: "\n" in it is a line break.
std::string gp_lines(const std::vector<std::string>& lines) {
  std::string out = "\"";
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (k) out += "\\n";
    for (char c : lines[k]) {
      if (c == '"' || c == '\\') out += '\\';
      out += printable(c);
    }
  }
  return out + "\"";
}

// Colour-blind safe palette (Okabe–Ito), 0 is black.
std::string colour(int k) {
  static const char* palette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                  "#E69F00", "#56B4E9", "#666666", "#882255"};
  if (k <= 0) return "'black'";
  return std::string("'") + palette[(k - 1) % 8] + "'";
}

// Filled circle, square, triangle, inverted triangle, diamond, then the open ones.
int point_type(int k) {
  static const int types[] = {7, 5, 9, 11, 13, 6, 4, 8, 10, 12};
  return types[((k % 10) + 10) % 10];
}

struct Size {
  std::string text;  ///< the terminal's "size ..." argument
};

// Panel size: pixels for png and svg, inches for pdf.
Size terminal_size(PictureFormat format, std::size_t rows, std::size_t columns) {
  const double r = static_cast<double>(rows), c = static_cast<double>(columns);
  // A single panel gets the width of one and a half, so that its title and legend fit.
  const double width = columns == 1 ? 1.5 : c;
  if (format == PictureFormat::pdf)
    return {significant(4.2 * width, 10) + "in," + significant(3.6 * r + 0.4, 10) + "in"};
  return {std::to_string(static_cast<int>(640 * width)) + "," +
          std::to_string(static_cast<int>(540 * r + 50))};
}

bool on_axis(double v, const PlotAxis& axis) {
  return std::isfinite(v) && (axis.scale == AxisScale::linear || v > 0.0);
}

// The low and high ends of an error bar, clipped to the axis range so that no bar leaves the
// panel (the first ϑ bins of β̄(ϑ) have bars far beyond it), and kept positive on a log axis.
std::pair<double, double> bar_ends(double v, double error, const PlotAxis& axis) {
  double lo = v, hi = v;
  if (std::isfinite(error)) {
    lo = v - std::abs(error);
    hi = v + std::abs(error);
  }
  if (axis.scale == AxisScale::log && !(lo > 0.0)) lo = v * 1e-3;
  if (axis.min) lo = std::max(lo, *axis.min), hi = std::max(hi, *axis.min);
  if (axis.max) lo = std::min(lo, *axis.max), hi = std::min(hi, *axis.max);
  return {lo, hi};
}

// Whether a curve draws its error bars along x (only measured values without a line) and y.
bool draws_x_bars(const PlotCurve& c) {
  return c.style == CurveStyle::symbols &&
         std::any_of(c.points.begin(), c.points.end(),
                     [](const PlotPoint& p) { return std::isfinite(p.x_error); });
}
bool draws_y_bars(const PlotCurve& c) {
  return c.style != CurveStyle::line &&
         std::any_of(c.points.begin(), c.points.end(),
                     [](const PlotPoint& p) { return std::isfinite(p.y_error); });
}

// The range of one axis: the ends given, and where an end is not given, the extent of what the
// panel draws along it (points and their error bars, within the given end) with a margin of 4 %
// of the span (on a log axis: its points, out to whole decades), so that no point sits on the
// border; stopped at the physical bounds. An end stays open (gnuplot's autoscale) when nothing is
// drawn.
PlotAxis resolved(const PlotAxis& axis, const std::vector<PlotCurve>& curves, bool along_x) {
  PlotAxis out = axis;
  if (axis.min && axis.max) return out;
  const bool log = axis.scale == AxisScale::log;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto take = [&](double v) {
    if (!std::isfinite(v) || (log && !(v > 0.0))) return;
    if ((axis.min && v < *axis.min) || (axis.max && v > *axis.max)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const PlotCurve& c : curves) {
    const bool bars = along_x ? draws_x_bars(c) : draws_y_bars(c);
    for (const PlotPoint& p : c.points) {
      const double v = along_x ? p.x : p.y;
      const double other = along_x ? p.y : p.x;
      if (!std::isfinite(v) || !std::isfinite(other)) continue;
      if (log && !(v > 0.0)) continue;
      take(v);
      const double error = along_x ? p.x_error : p.y_error;
      // On a log axis the bars do not set the range: a bar down to nearly 0 would stretch it
      // over decades of nothing (they are clipped to it instead).
      if (bars && !log && std::isfinite(error)) {
        take(v - std::abs(error));
        take(v + std::abs(error));
      }
    }
  }
  if (!(lo <= hi)) return out;
  if (axis.min) lo = *axis.min;
  if (axis.max) hi = *axis.max;
  if (log) {  // whole decades, so that the axis has labelled tics, and a margin inside them
    if (!axis.min) lo = std::pow(10.0, std::floor(std::log10(lo) - 0.02));
    if (!axis.max) hi = std::pow(10.0, std::ceil(std::log10(hi) + 0.02));
  } else {
    // Points that differ only in the last digits (a realised ν of 0.799992 beside 0.800002)
    // are drawn as one value would be: a span of 1e-5 would have tics of equal labels.
    const double magnitude = std::max(std::abs(lo), std::abs(hi));
    const double span = hi - lo > 1e-3 * magnitude ? hi - lo
                        : magnitude != 0.0         ? 0.2 * magnitude
                                                   : 1.0;
    if (!axis.min) lo -= 0.04 * span;
    if (!axis.max) hi += 0.04 * span;
  }
  if (axis.lowest && !axis.min) lo = std::max(lo, *axis.lowest);
  if (axis.highest && !axis.max) hi = std::min(hi, *axis.highest);
  if (!(lo < hi)) return out;
  out.min = lo;
  out.max = hi;
  return out;
}

class Script {
 public:
  void line(const std::string& text) { text_ << text << "\n"; }

  // One curve's data block; "" when no point can be drawn on these axes.
  std::string data(const PlotCurve& c, const PlotPanel& panel, bool x_bars, bool y_bars) {
    std::ostringstream block;
    bool any = false;
    for (const PlotPoint& p : c.points) {
      if (!on_axis(p.x, panel.x) || !on_axis(p.y, panel.y)) continue;
      any = true;
      block << significant(p.x, 10) << " " << significant(p.y, 10);
      if (x_bars) {
        const auto [lo, hi] = bar_ends(p.x, p.x_error, panel.x);
        block << " " << significant(lo, 10) << " " << significant(hi, 10);
      }
      if (y_bars) {
        const auto [lo, hi] = bar_ends(p.y, p.y_error, panel.y);
        block << " " << significant(lo, 10) << " " << significant(hi, 10);
      }
      block << "\n";
    }
    if (!any) return "";
    const std::string name = "$d" + std::to_string(++blocks_);
    text_ << name << " << EOD\n" << block.str() << "EOD\n";
    return name;
  }
  std::string str() const { return text_.str(); }

 private:
  std::ostringstream text_;
  int blocks_ = 0;
};

std::string title_clause(const std::string& title) {
  return title.empty() ? " notitle" : " title " + gp_string(title);
}

// "<block> using ... with ..." for one curve, or "" when it has nothing to draw.
std::string element(Script& s, const PlotCurve& c, const PlotPanel& panel) {
  const bool any_x = std::any_of(c.points.begin(), c.points.end(),
                                 [](const PlotPoint& p) { return std::isfinite(p.x_error); });
  const bool any_y = std::any_of(c.points.begin(), c.points.end(),
                                 [](const PlotPoint& p) { return std::isfinite(p.y_error); });
  const std::string lc = " lc rgb " + colour(c.colour);
  if (c.style == CurveStyle::line && c.points.empty() && !c.title.empty())
    return "NaN with lines lw 2 dt " + std::to_string(c.dash) + lc + title_clause(c.title);
  if (c.legend_only && !c.title.empty())
    return "NaN with points pt " + std::to_string(point_type(c.symbol)) + " ps 1.1" + lc +
           title_clause(c.title);
  if (c.style == CurveStyle::line) {
    const std::string b = s.data(c, panel, false, false);
    if (b.empty()) return "";
    return b + " using 1:2 with lines lw 2 dt " + std::to_string(c.dash) + lc +
           title_clause(c.title);
  }
  const bool x_bars = any_x && c.style == CurveStyle::symbols;
  const std::string b = s.data(c, panel, x_bars, any_y);
  if (b.empty()) return "";
  const std::string pt = " pt " + std::to_string(point_type(c.symbol)) + " ps 1.1";
  std::string with;
  if (c.style == CurveStyle::symbols_joined) {
    with = any_y ? "using 1:2:3:4 with yerrorlines" : "using 1:2 with linespoints";
  } else if (x_bars && any_y) {
    with = "using 1:2:3:4:5:6 with xyerrorbars";
  } else if (x_bars) {
    with = "using 1:2:3:4 with xerrorbars";
  } else if (any_y) {
    with = "using 1:2:3:4 with yerrorbars";
  } else {
    with = "using 1:2 with points";
  }
  return b + " " + with + pt + lc + title_clause(c.title);
}

void axis_settings(Script& s, const PlotAxis& axis, const char* name) {
  s.line(std::string("set ") + name + "label " + gp_string(axis.label));
  s.line(std::string(axis.scale == AxisScale::log ? "set logscale " : "unset logscale ") + name);
  s.line(std::string("set format ") + name + " " +
         (axis.scale == AxisScale::log ? "'10^{%T}'" : "'% h'"));
  s.line(std::string("set ") + name + "range [" + (axis.min ? significant(*axis.min, 10) : "*") +
         ":" + (axis.max ? significant(*axis.max, 10) : "*") + "]");
  s.line(std::string("set ") + name + "tics " +
         (axis.tic_step ? significant(*axis.tic_step, 10) : "autofreq"));
}

void panel_script(Script& s, const PlotPanel& asked) {
  PlotPanel panel = asked;
  panel.x = resolved(asked.x, asked.curves, true);
  panel.y = resolved(asked.y, asked.curves, false);
  s.line("set title " + gp_string(panel.title));
  axis_settings(s, panel.x, "x");
  axis_settings(s, panel.y, "y");
  std::vector<std::string> elements;
  for (const PlotCurve& c : panel.curves)
    if (std::string e = element(s, c, panel); !e.empty()) elements.push_back(std::move(e));
  if (elements.empty()) {
    s.line("set label 99 'no data' at graph 0.5, 0.5 center");
    s.line("plot NaN notitle");
    s.line("unset label 99");
    return;
  }
  std::string command = "plot ";
  for (std::size_t i = 0; i < elements.size(); ++i)
    command += (i ? ", \\\n     " : "") + elements[i];
  s.line(command);
}

bool runs_ok(const std::string& command) {
  return std::system(command.c_str()) == 0;
}

}  // namespace

std::optional<PictureFormat> parse_picture_format(std::string_view name) {
  if (name == "png") return PictureFormat::png;
  if (name == "pdf") return PictureFormat::pdf;
  if (name == "svg") return PictureFormat::svg;
  return std::nullopt;
}

std::string extension(PictureFormat format) {
  switch (format) {
    case PictureFormat::png:
      return "png";
    case PictureFormat::pdf:
      return "pdf";
    case PictureFormat::svg:
      return "svg";
  }
  return "png";
}

std::optional<fs::path> find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::istringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

std::optional<Gnuplot> detect_gnuplot(PictureFormat format) {
  const auto exe = find_gnuplot();
  if (!exe) return std::nullopt;
  std::vector<const char*> terminals;
  switch (format) {
    case PictureFormat::png:
      terminals = {"pngcairo", "png"};
      break;
    case PictureFormat::pdf:
      terminals = {"pdfcairo"};
      break;
    case PictureFormat::svg:
      terminals = {"svg"};
      break;
  }
  for (const char* terminal : terminals) {
    if (runs_ok(quoted_for_shell(exe->string()) + " -e " +
                quoted_for_shell(std::string("set terminal ") + terminal) + " >/dev/null 2>&1"))
      return Gnuplot{*exe, terminal, format};
  }
  return std::nullopt;
}

std::string plot_script(const Figure& figure, const std::string& output, const Gnuplot& gnuplot) {
  if (!figure.plot || figure.plot->panels.empty())
    throw std::invalid_argument("figure " + std::to_string(figure.number) +
                                " was skipped: nothing to plot");
  const PlotSpec& spec = *figure.plot;
  const std::size_t n = spec.panels.size();
  const std::size_t columns = std::clamp<std::size_t>(spec.columns, 1, n);
  const std::size_t rows = (n + columns - 1) / columns;
  Script s;
  s.line("# spinshear figure " + std::to_string(figure.number) + ": " + figure.title);
  s.line("# written by `spinshear tables --plot`; redraw from this folder with: gnuplot figure" +
         std::to_string(figure.number) + ".gp");
  const bool vector = gnuplot.format != PictureFormat::png;
  s.line(
      "set terminal " + gnuplot.terminal + " size " +
      terminal_size(gnuplot.format, rows, columns).text + " enhanced" +
      (gnuplot.terminal == "png" ? "" : " font 'Sans," + std::string(vector ? "9" : "11") + "'") +
      (gnuplot.terminal == "svg" ? " background rgb 'white'" : ""));
  s.line("set output " + gp_string(output));
  s.line("set encoding utf8");
  s.line("set grid lc rgb '#e0e0e0'");
  // Legends go under each panel, never over the data; the extra height keeps the key's first
  // row off the x label, which gnuplot otherwise sets on it.
  s.line(
      "set key below center horizontal maxcols 2 Left reverse samplen 2.5 spacing 1.1 height 1.5");
  s.line("set bars small");
  s.line("set clip two");
  std::vector<std::string> title{spec.title};
  title.insert(title.end(), spec.footnotes.begin(), spec.footnotes.end());
  s.line("set multiplot layout " + std::to_string(rows) + "," + std::to_string(columns) +
         " title " + gp_lines(title) + " font '," + (vector ? "10" : "13") + "'");
  for (const PlotPanel& panel : spec.panels) panel_script(s, panel);
  s.line("unset multiplot");
  s.line("unset output");
  return s.str();
}

fs::path plot_figure(const Figure& figure, const fs::path& directory, const Gnuplot& gnuplot) {
  const std::string stem = "figure" + std::to_string(figure.number);
  const std::string picture_name = stem + "." + extension(gnuplot.format);
  const fs::path picture = directory / picture_name;
  const fs::path script = directory / (stem + ".gp");
  const fs::path log = directory / (stem + ".gp.log");
  schema::write_output_file(script, "--out", plot_script(figure, picture_name, gnuplot));
  // Run from the script's folder: the script names its output relative to itself.
  const fs::path folder = directory.empty() ? fs::path(".") : directory;
  const std::string command = "cd " + quoted_for_shell(folder.string()) + " && " +
                              quoted_for_shell(gnuplot.executable.string()) + " " +
                              quoted_for_shell(stem + ".gp") + " >" +
                              quoted_for_shell(stem + ".gp.log") + " 2>&1";
  const bool ok = runs_ok(command);
  std::ifstream in(log);
  std::stringstream messages;
  messages << in.rdbuf();
  in.close();
  std::error_code ec;
  if (!ok || !fs::exists(picture) || fs::file_size(picture) == 0) {
    fs::remove(picture, ec);  // a half-drawn picture would pass for the figure
    throw std::runtime_error("gnuplot failed on " + script.string() + ": " + messages.str());
  }
  if (messages.str().empty()) fs::remove(log, ec);
  return picture;
}

}  // namespace spinshear::analysis
