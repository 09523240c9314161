#include "spinshear/analysis/plots.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace spinshear::analysis {

namespace fs = std::filesystem;

namespace {

std::string quoted_for_shell(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A gnuplot single-quoted string ('' is a literal quote).
std::string gp_string(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

const Table* find_table(const Figure& figure, const std::string& name) {
  for (const Table& t : figure.tables)
    if (t.name() == name) return &t;
  return nullptr;
}

const Table& table(const Figure& figure, const std::string& name) {
  if (const Table* t = find_table(figure, name)) return *t;
  throw std::invalid_argument("figure " + std::to_string(figure.number) + " has no table " + name);
}

// Rows of a table grouped by the values of `keys`, in order of first appearance.
struct Group {
  std::vector<double> key;
  std::vector<std::size_t> rows;
};
std::vector<Group> groups(const Table& t, const std::vector<std::string>& keys) {
  std::vector<Group> out;
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    std::vector<double> key;
    for (const auto& k : keys) key.push_back(t.number(r, k));
    auto it = std::find_if(out.begin(), out.end(), [&](const Group& g) { return g.key == key; });
    if (it == out.end()) {
      out.push_back({key, {}});
      it = out.end() - 1;
    }
    it->rows.push_back(r);
  }
  return out;
}

std::string nu_mu_title(const Group& g) {
  return "ν = " + num(g.key[0]) + ", μ = " + num(g.key[1]);
}

class Script {
 public:
  // An inline data block of `columns` over `rows` (sorted by the first column when asked);
  // returns its name, or "" when no row has finite values in the first two columns.
  std::string data(const Table& t, std::vector<std::size_t> rows,
                   const std::vector<std::string>& columns, bool sort_by_first = false) {
    if (sort_by_first)
      std::sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) {
        return t.number(a, columns[0]) < t.number(b, columns[0]);
      });
    std::ostringstream block;
    bool any = false;
    for (std::size_t r : rows) {
      std::vector<double> values;
      for (const auto& c : columns) values.push_back(t.number(r, c));
      if (!std::isfinite(values[0]) || (values.size() > 1 && !std::isfinite(values[1]))) continue;
      any = true;
      for (std::size_t i = 0; i < values.size(); ++i)
        block << (i ? " " : "") << (std::isfinite(values[i]) ? num(values[i]) : std::string("NaN"));
      block << "\n";
    }
    if (!any) return "";
    const std::string name = "$d" + std::to_string(++blocks_);
    text_ << name << " << EOD\n" << block.str() << "EOD\n";
    return name;
  }
  void line(const std::string& text) { text_ << text << "\n"; }
  // One plot command over the elements that have data; a placeholder when none has.
  void plot(const std::vector<std::string>& elements) {
    std::vector<std::string> present;
    for (const auto& e : elements)
      if (!e.empty()) present.push_back(e);
    if (present.empty()) {
      text_
          << "set label 99 'no data' at graph 0.5, 0.5 center\nplot NaN notitle\nunset label 99\n";
      return;
    }
    text_ << "plot ";
    for (std::size_t i = 0; i < present.size(); ++i)
      text_ << (i ? ", \\\n     " : "") << present[i];
    text_ << "\n";
  }
  std::string str() const { return text_.str(); }

 private:
  std::ostringstream text_;
  int blocks_ = 0;
};

// "<block> using ... with ..." or "" when the block is empty.
std::string element(const std::string& block, const std::string& rest) {
  return block.empty() ? std::string() : block + " " + rest;
}

struct Layout {
  int rows = 1, columns = 1, width = 900, height = 650;
};
Layout layout_for(std::size_t panels) {
  if (panels <= 1) return {1, 1, 900, 650};
  if (panels == 2) return {1, 2, 1500, 620};
  if (panels == 3) return {1, 3, 2000, 760};
  return {2, 2, 1500, 1150};
}

void header(Script& s, const Figure& f, const fs::path& png, const std::string& terminal,
            const Layout& l) {
  s.line("# spinshear figure " + std::to_string(f.number) + ": " + f.title);
  s.line("# written by `spinshear tables --plot`; rerun with: gnuplot figure" +
         std::to_string(f.number) + ".gp");
  s.line("set terminal " + terminal + " size " + std::to_string(l.width) + "," +
         std::to_string(l.height) + " enhanced font 'Sans,12'");
  s.line("set output " + gp_string(png.string()));
  s.line("set grid lc rgb '#dddddd'");
  s.line("set key top left Left reverse samplen 2 font ',10'");
  s.line("set bars small");
  s.line("set pointsize 1.2");
}

void multiplot(Script& s, const Layout& l, const std::string& title) {
  s.line("set multiplot layout " + std::to_string(l.rows) + "," + std::to_string(l.columns) +
         " title " + gp_string(title) + " font ',14'");
}

const char* kGammaDot = "γ̇";

// Filled symbols, one per group: circle, square, triangle, inverted triangle, diamond.
std::string filled_point(int k) {
  static const int types[] = {7, 5, 9, 11, 13};
  return std::to_string(types[(k - 1) % 5]);
}

// Figure 1: σ̃_+ and σ̃_− vs r, one symbol per shear rate.
void figure1_script(Script& s, const Figure& f) {
  const Table& t = table(f, "figure1");
  const auto by_rate = groups(t, {"gamma_dot"});
  multiplot(s, layout_for(2), "Bagnold collapse at ν = 0.7, μ = 0.3");
  for (const char* q : {"sigma_plus_tilde", "sigma_minus_tilde"}) {
    s.line("set xlabel 'r = R/" + std::string(kGammaDot) + "'");
    s.line(std::string("set ylabel '") + (q[6] == 'p' ? "σ_+" : "σ_-") + " / (m " + kGammaDot +
           "^2)'");
    std::vector<std::string> e;
    int k = 0;
    for (const Group& g : by_rate) {
      ++k;
      const auto b = s.data(t, g.rows, {"r", q, "r_err", std::string(q) + "_err"}, true);
      e.push_back(element(b, "using 1:2:3:4 with xyerrorbars pt " + filled_point(k) + " lc " +
                                 std::to_string(k) + " title '" + kGammaDot + " = " +
                                 num(g.key[0]) + "'"));
    }
    s.plot(e);
  }
  s.line("unset multiplot");
}

// Geometric-mean prefactor c of y ≈ c x^k over the finite positive points of the rows whose
// `side` column is `side` (0: every row).
double prefactor(const Table& t, const std::string& x, const std::string& y, double k,
                 double side) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    if (side != 0.0 && t.number(r, "side") != side) continue;
    const double xv = t.number(r, x), yv = t.number(r, y);
    if (xv > 0 && yv > 0 && std::isfinite(xv) && std::isfinite(yv)) {
      sum += std::log(yv) - k * std::log(xv);
      ++n;
    }
  }
  return n > 0 ? std::exp(sum / n) : std::nan("");
}

// Figure 2: g0 vs ν with the low-density line; p̃ and g0 vs |ν − ν_J| (log-log).
void figure2_script(Script& s, const Figure& f) {
  const Table& g = table(f, "figure2_g0");
  const Table* j = find_table(f, "figure2_jamming");
  const Layout l = layout_for(j ? 2 : 1);
  multiplot(s, l, "Contact value and the approach to jamming at R = 0");
  s.line("set xlabel 'ν'");
  s.line("set ylabel 'g_0'");
  s.line("set xrange [0:*]");
  std::vector<std::string> e;
  int k = 0;
  for (const Group& grp : groups(g, {"mu", "gamma_dot"})) {
    ++k;
    const auto b = s.data(g, grp.rows, {"nu", "g0", "g0_err"}, true);
    e.push_back(element(b, "using 1:2:3 with yerrorbars pt 7 lc " + std::to_string(k) +
                               " title 'μ = " + num(grp.key[0]) + ", " + kGammaDot + " = " +
                               num(grp.key[1]) + "'"));
  }
  e.push_back(
      "[0:0.6] 1 + x*(8.0/3 - 2*sqrt(3)/pi) with lines lc rgb 'black' dt 2 title "
      "'1 + ν(8/3 - 2√3/π) (corrected coefficient)'");
  s.plot(e);
  if (!j) {
    s.line("unset multiplot");
    return;
  }
  s.line("set xrange [*:*]");
  s.line("set logscale xy");
  s.line("set xlabel '|ν - ν_J|'");
  s.line("set ylabel 'p / (m " + std::string(kGammaDot) + "^2),  g_0'");
  s.line("set format y '10^{%T}'");
  std::vector<std::string> e2;
  for (const Group& side : groups(*j, {"side"})) {
    const bool below = side.key[0] < 0;
    const std::string where = below ? "ν < ν_J" : "ν > ν_J";
    const auto p = s.data(*j, side.rows, {"delta_nu", "p_tilde", "p_tilde_err"}, true);
    e2.push_back(element(p, "using 1:2:3 with yerrorbars pt " + std::string(below ? "7" : "6") +
                                " lc 1 title 'p/(m" + kGammaDot + "^2), " + where + "'"));
    const auto g0 = s.data(*j, side.rows, {"delta_nu", "g0", "g0_err"}, true);
    e2.push_back(element(g0, "using 1:2:3 with yerrorbars pt " + std::string(below ? "5" : "4") +
                                 " lc 2 title 'g_0, " + where + "'"));
  }
  // The reference lines go through the geometric mean of p̃ on their side of ν_J: |δν|^-4 below
  // (all points when none is below), |δν|^4 above (only when a point is above).
  double c_minus = prefactor(*j, "delta_nu", "p_tilde", -4.0, -1.0);
  if (!std::isfinite(c_minus)) c_minus = prefactor(*j, "delta_nu", "p_tilde", -4.0, 0.0);
  const double c_plus = prefactor(*j, "delta_nu", "p_tilde", 4.0, 1.0);
  if (std::isfinite(c_minus))
    e2.push_back(num(c_minus) + "*x**-4 with lines lc rgb 'black' dt 2 title '∝ |δν|^{-4}'");
  if (std::isfinite(c_plus))
    e2.push_back(num(c_plus) + "*x**4 with lines lc rgb 'gray40' dt 4 title '∝ |δν|^{4}'");
  s.plot(e2);
  s.line("unset multiplot");
}

// Figure 3: P(n_int), one curve per (ν, μ), log y.
void figure3_script(Script& s, const Figure& f) {
  const Table& t = table(f, "figure3");
  s.line("set title 'Interference number at R = 0' font ',14'");
  s.line("set xlabel 'n_{int}'");
  s.line("set ylabel 'P(n_{int})'");
  s.line("set logscale y");
  s.line("set format y '10^{%T}'");
  s.line("set key top right");
  std::vector<std::string> e;
  int k = 0;
  for (const Group& g : groups(t, {"nu_requested", "mu"})) {
    ++k;
    const auto b = s.data(t, g.rows, {"n_int", "P", "P_err"}, true);
    e.push_back(element(b, "using 1:2:3 with yerrorlines pt " + filled_point(k) + " lc " +
                               std::to_string(k) + " title '" + nu_mu_title(g) + "'"));
  }
  s.plot(e);
}

// Figure 4: β̄(ϑ) with Walton–Braun, Δβ(ϑ), P(ϑ) with cos ϑ and the spin model.
void figure4_script(Script& s, const Figure& f) {
  const Table& t = table(f, "figure4");
  const Table& ref = table(f, "figure4_reference");
  const auto series = groups(t, {"nu_requested", "mu"});
  const auto by_mu = groups(ref, {"mu"});
  multiplot(s, layout_for(3), "Collision statistics per (ν, μ)");
  s.line("set key below horizontal maxcols 2 font ',10'");
  s.line("set xlabel 'ϑ [deg]'");
  s.line("set xrange [0:90]");
  s.line("set xtics 15");
  s.line("set ylabel 'β̄(ϑ)'");
  s.line("set yrange [-1.5:1.5]");
  std::vector<std::string> e;
  int k = 0;
  for (const Group& g : series) {
    ++k;
    const auto b = s.data(t, g.rows, {"theta", "beta_mean", "beta_mean_err"});
    e.push_back(element(b, "using ($1*180/pi):2:3 with yerrorbars pt 7 lc " + std::to_string(k) +
                               " title '" + nu_mu_title(g) + "'"));
  }
  int dash = 1;
  for (const Group& g : by_mu) {
    const auto b = s.data(ref, g.rows, {"theta", "beta_walton_braun"});
    e.push_back(element(b, "using ($1*180/pi):2 with lines lc rgb 'black' dt " +
                               std::to_string(++dash) +
                               " title 'Walton-Braun, μ = " + num(g.key[0]) + "'"));
  }
  s.plot(e);
  // Δβ spans decades: β = −ξ̌_t/ξ_t is large where ξ_t → 0 (grazing ϑ → 0).
  s.line("set ylabel 'Δβ(ϑ)'");
  s.line("set yrange [*:*]");
  s.line("set logscale y");
  s.line("set format y '10^{%T}'");
  e.clear();
  k = 0;
  for (const Group& g : series) {
    ++k;
    const auto b = s.data(t, g.rows, {"theta", "beta_std"});
    e.push_back(element(b, "using ($1*180/pi):2 with linespoints pt 7 lc " + std::to_string(k) +
                               " title '" + nu_mu_title(g) + "'"));
  }
  s.plot(e);
  s.line("unset logscale y");
  s.line("set format y '% h'");
  s.line("set ylabel 'P(ϑ) [1/rad]'");
  s.line("set yrange [0:*]");
  e.clear();
  k = 0;
  for (const Group& g : series) {
    ++k;
    const auto b = s.data(t, g.rows, {"theta", "P_theta", "P_theta_err"});
    e.push_back(element(b, "using ($1*180/pi):2:3 with yerrorbars pt 7 lc " + std::to_string(k) +
                               " title '" + nu_mu_title(g) + "'"));
  }
  if (!by_mu.empty()) {
    const auto b = s.data(ref, by_mu.front().rows, {"theta", "P_no_spin", "P_spin_model"});
    e.push_back(
        element(b, "using ($1*180/pi):2 with lines lc rgb 'black' dt 2 title 'cos ϑ (no spin)'"));
    e.push_back(
        element(b, "using ($1*180/pi):3 with lines lc rgb 'black' dt 1 title 'spin model'"));
  }
  s.plot(e);
  s.line("unset multiplot");
}

// Figure 5: β̄ and β_eff ± Δβ vs ν, per μ.
void figure5_script(Script& s, const Figure& f) {
  const Table& t = table(f, "figure5");
  s.line("set title 'Mean and effective roughness' font ',14'");
  s.line("set xlabel 'ν'");
  s.line("set ylabel 'β'");
  // β_eff lies in [−1, 1]; a Δβ that is only indicative (minimum on a bound) may be huge.
  s.line("set yrange [-1.5:1.5]");
  s.line("set key top right");
  std::vector<std::string> e;
  int k = 0;
  for (const Group& g : groups(t, {"mu"})) {
    ++k;
    const auto bar = s.data(t, g.rows, {"nu", "beta_bar", "beta_bar_err"}, true);
    e.push_back(element(bar, "using 1:2:3 with yerrorlines pt 7 lc " + std::to_string(k) +
                                 " title 'β̄, μ = " + num(g.key[0]) + "'"));
    const auto eff = s.data(t, g.rows, {"nu", "beta_eff", "delta_beta"}, true);
    e.push_back(element(eff, "using ($1+0.005):2:3 with yerrorlines pt 4 dt 2 lc " +
                                 std::to_string(k) + " title 'β_{eff} ± Δβ, μ = " + num(g.key[0]) +
                                 "'"));
  }
  s.plot(e);
}

// Panels of a table grouped by (ν, μ), one per series.
std::vector<Group> panels(const Table& t) {
  return groups(t, {"nu_requested", "mu"});
}

// Figure 6: σ̃_+^(c), σ̃_+^(k), −σ̃_− vs −r with Lun's theory at β̄ (solid) and β_eff (dashed).
void figure6_script(Script& s, const Figure& f) {
  const Table& t = table(f, "figure6");
  const auto ps = panels(t);
  multiplot(s, layout_for(ps.size()),
            "Stresses against Lun's theory: solid β = β̄, dashed β = β_{eff}");
  s.line("set logscale y");
  s.line("set format y '10^{%T}'");
  s.line("set xlabel '-r'");
  s.line("set ylabel 'stress / (m " + std::string(kGammaDot) + "^2)'");
  s.line("set key top left");
  struct Quantity {
    const char *column, *bar, *eff, *title;
    int pt;
  };
  const Quantity quantities[] = {{"sigma_plus_contact_tilde", "lun_sigma_plus_contact_beta_bar",
                                  "lun_sigma_plus_contact_beta_eff", "σ_+^{(c)}", 7},
                                 {"sigma_plus_kinetic_tilde", "lun_sigma_plus_kinetic_beta_bar",
                                  "lun_sigma_plus_kinetic_beta_eff", "σ_+^{(k)}", 5},
                                 {"minus_sigma_minus_tilde", "lun_minus_sigma_minus_beta_bar",
                                  "lun_minus_sigma_minus_beta_eff", "-σ_-", 9}};
  for (const Group& g : ps) {
    s.line("set title '" + nu_mu_title(g) + "'");
    std::vector<std::string> e;
    int k = 0;
    for (const Quantity& q : quantities) {
      ++k;
      const std::string lc = " lc " + std::to_string(k);
      const auto b = s.data(
          t, g.rows, {"minus_r", q.column, "minus_r_err", std::string(q.column) + "_err"}, true);
      e.push_back(element(b, "using 1:2:3:4 with xyerrorbars pt " + std::to_string(q.pt) + lc +
                                 " title '" + q.title + "'"));
      const auto bar = s.data(t, g.rows, {"minus_r", q.bar}, true);
      e.push_back(element(bar, "using 1:2 with lines dt 1" + lc + " notitle"));
      const auto eff = s.data(t, g.rows, {"minus_r", q.eff}, true);
      e.push_back(element(eff, "using 1:2 with lines dt 2" + lc + " notitle"));
    }
    s.plot(e);
  }
  s.line("unset multiplot");
}

// Figure 7: Φ̃ vs −r with the fit A + B r² and Kanatani's Φ_K, one panel per μ.
void figure7_script(Script& s, const Figure& f) {
  const Table& t = table(f, "figure7");
  const auto ps = panels(t);
  multiplot(s, layout_for(ps.size()), "Dissipation function at ν = 0.8");
  s.line("set xlabel '-r'");
  s.line("set ylabel 'Φ / (m " + std::string(kGammaDot) + "^3)'");
  for (const Group& g : ps) {
    s.line("set title '" + nu_mu_title(g) + "'");
    const auto sim =
        s.data(t, g.rows, {"minus_r", "Phi_tilde", "minus_r_err", "Phi_tilde_err"}, true);
    const auto fit = s.data(t, g.rows, {"minus_r", "Phi_fit"}, true);
    const auto k = s.data(t, g.rows, {"minus_r", "Phi_K_tilde", "Phi_K_tilde_err"}, true);
    s.plot({element(sim, "using 1:2:3:4 with xyerrorbars pt 7 lc 1 title 'simulation'"),
            element(fit, "using 1:2 with lines lc 1 title 'fit A + B r^2'"),
            element(k, "using 1:2 with lines dt 2 lc 2 title 'Φ_K (Kanatani)'"),
            element(k, "using 1:2:3 with yerrorbars pt 4 lc 2 notitle")});
  }
  s.line("unset multiplot");
}

// Figure 8: σ̃_+ and −σ̃_− vs −r with the direct fits (solid) and Kanatani's decomposition (dashed).
void figure8_script(Script& s, const Figure& f) {
  const Table& t = table(f, "figure8");
  const auto ps = panels(t);
  multiplot(s, layout_for(ps.size()),
            "Stresses at ν = 0.8: direct fits (solid) and Kanatani (dashed)");
  s.line("set xlabel '-r'");
  s.line("set ylabel 'stress / (m " + std::string(kGammaDot) + "^2)'");
  for (const Group& g : ps) {
    s.line("set title '" + nu_mu_title(g) + "'");
    const auto plus = s.data(
        t, g.rows, {"minus_r", "sigma_plus_tilde", "minus_r_err", "sigma_plus_tilde_err"}, true);
    const auto minus = s.data(
        t, g.rows,
        {"minus_r", "minus_sigma_minus_tilde", "minus_r_err", "minus_sigma_minus_tilde_err"}, true);
    const auto fit_plus = s.data(t, g.rows, {"minus_r", "fit_sigma_plus"}, true);
    const auto fit_minus = s.data(t, g.rows, {"minus_r", "fit_minus_sigma_minus"}, true);
    const auto k_plus = s.data(t, g.rows, {"minus_r", "kanatani_sigma_plus"}, true);
    const auto k_minus = s.data(t, g.rows, {"minus_r", "kanatani_minus_sigma_minus"}, true);
    s.plot({element(plus, "using 1:2:3:4 with xyerrorbars pt 7 lc 1 title 'σ_+'"),
            element(minus, "using 1:2:3:4 with xyerrorbars pt 5 lc 2 title '-σ_-'"),
            element(fit_plus, "using 1:2 with lines lc 1 title 'A_+ + B_+ r^2'"),
            element(fit_minus, "using 1:2 with lines lc 2 title '-A_- r'"),
            element(k_plus, "using 1:2 with lines dt 2 lc 1 title 'A + (B/3) r^2'"),
            element(k_minus, "using 1:2 with lines dt 2 lc 2 title '-(B/3) r'")});
  }
  s.line("unset multiplot");
}

std::size_t panel_count(const Figure& f) {
  switch (f.number) {
    case 1:
      return 2;
    case 2:
      return find_table(f, "figure2_jamming") ? 2 : 1;
    case 4:
      return 3;
    case 6:
      return panels(table(f, "figure6")).size();
    case 7:
      return panels(table(f, "figure7")).size();
    case 8:
      return panels(table(f, "figure8")).size();
    default:
      return 1;
  }
}

bool runs_ok(const std::string& command) {
  return std::system(command.c_str()) == 0;
}

}  // namespace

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

std::optional<Gnuplot> detect_gnuplot() {
  const auto exe = find_gnuplot();
  if (!exe) return std::nullopt;
  for (const char* terminal : {"pngcairo", "png"}) {
    if (runs_ok(quoted_for_shell(exe->string()) + " -e " +
                quoted_for_shell(std::string("set terminal ") + terminal) + " >/dev/null 2>&1"))
      return Gnuplot{*exe, terminal};
  }
  return std::nullopt;
}

std::string plot_script(const Figure& figure, const fs::path& png, const std::string& terminal) {
  if (figure.tables.empty())
    throw std::invalid_argument("figure " + std::to_string(figure.number) +
                                " was skipped: nothing to plot");
  Script s;
  header(s, figure, png, terminal, layout_for(panel_count(figure)));
  switch (figure.number) {
    case 1:
      figure1_script(s, figure);
      break;
    case 2:
      figure2_script(s, figure);
      break;
    case 3:
      figure3_script(s, figure);
      break;
    case 4:
      figure4_script(s, figure);
      break;
    case 5:
      figure5_script(s, figure);
      break;
    case 6:
      figure6_script(s, figure);
      break;
    case 7:
      figure7_script(s, figure);
      break;
    case 8:
      figure8_script(s, figure);
      break;
    default:
      throw std::invalid_argument("no picture is defined for figure " +
                                  std::to_string(figure.number));
  }
  s.line("unset output");
  return s.str();
}

fs::path plot_figure(const Figure& figure, const fs::path& directory, const Gnuplot& gnuplot) {
  const std::string stem = "figure" + std::to_string(figure.number);
  const fs::path png = directory / (stem + ".png");
  const fs::path script = directory / (stem + ".gp");
  const fs::path log = directory / (stem + ".gp.log");
  {
    std::ofstream out(script, std::ios::binary | std::ios::trunc);
    out << plot_script(figure, png, gnuplot.terminal);
    if (!out) throw std::runtime_error("cannot write " + script.string());
  }
  const std::string command = quoted_for_shell(gnuplot.executable.string()) + " " +
                              quoted_for_shell(script.string()) + " >" +
                              quoted_for_shell(log.string()) + " 2>&1";
  const bool ok = runs_ok(command);
  std::ifstream in(log);
  std::stringstream messages;
  messages << in.rdbuf();
  in.close();
  if (!ok || !fs::exists(png) || fs::file_size(png) == 0) {
    throw std::runtime_error("gnuplot failed on " + script.string() + ": " + messages.str());
  }
  std::error_code ec;
  if (messages.str().empty()) fs::remove(log, ec);
  return png;
}

}  // namespace spinshear::analysis
