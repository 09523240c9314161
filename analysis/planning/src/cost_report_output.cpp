// The accuracy-versus-cost report as Markdown (docs/accuracy.md) and as a picture of error
// against CPU seconds (gnuplot).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "spinshear/analysis/plots.hpp"
#include "spinshear/planning/cost_report.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/output_file.hpp"

namespace spinshear::planning {

using namespace analysis;
using schema::fixed;
using schema::significant;

namespace {
std::string signed_percent(const Estimate& e) {
  if (!e.available()) return "—";
  return fmt::format("{:+.1f} ± {:.1f}", 100 * e.mean,
                     100 * (std::isfinite(e.error) ? e.error : 0.0));
}
std::string percent(const Estimate& e) {
  if (!e.available()) return "—";
  return fmt::format("{:.1f} ± {:.1f} %", 100 * e.mean,
                     100 * (std::isfinite(e.error) ? e.error : 0.0));
}
// A table cell: "—" for a number that is not there.
std::string number_cell(double v, int decimals = -1) {
  if (!std::isfinite(v)) return "—";
  return decimals < 0 ? significant(v, 3) : fixed(v, decimals);
}
std::string cell(const CostPoint::Compared& c) {
  if (!c.deviation.available()) return "—";
  std::string text = signed_percent(c.deviation);
  if (std::isfinite(c.spread)) text += " (" + number_cell(100 * c.spread, 1) + ")";
  return text;
}
}  // namespace

std::string cost_markdown(const CostReport& report, const std::string& machine) {
  std::ostringstream md;
  md << "Measured on: " << machine << "\n\n";
  md << "Each cell is the deviation (x − x_ref)/|x_ref| in % of the replica mean from the knob's "
        "most accurate setting (★), ± the noise of that difference (the larger of the replicas' "
        "standard error and the block-average error, of both settings), and in brackets the "
        "replicas' spread (their standard deviation, in % of |x_ref|): a deviation within its "
        "noise is no measured bias. — : not compared (the reference is zero within five "
        "standard errors, as σ̃_− without torque). Cost is the CPU seconds of one run "
        "(getrusage, all its threads) and its particle-steps. A setting is within a tolerance "
        "(✓) when |deviation| + noise is within it for every compared quantity (5 %, β_eff "
        "10 %).\n";
  std::string state;
  for (const CostSeries& s : report.series) {
    if (s.state != state) {
      state = s.state;
      md << "\n### " << state << "\n";
    }
    md << "\n**" << name(s.knob) << "** (" << unit(s.knob, *s.points.front().run) << ")\n\n| value";
    for (Quantity q : kQuantities) md << " | " << symbol(q);
    md << " | abs(Φ − D − D_n)/(D + D_n) | CPU s | particle-steps | 5 % |\n|---";
    for (std::size_t k = 0; k < kQuantityCount + 4; ++k) md << "|---";
    md << "|\n";
    for (const CostPoint& p : s.points) {
      md << "| " << p.value_text << (p.reference ? " ★" : "")
         << (p.runs.size() > 1 ? "" : " (1 run)");
      for (Quantity q : kQuantities) md << " | " << cell(p[q]);
      md << " | " << percent(p.energy_balance) << " | " << number_cell(cost_seconds(p), 1) << " | "
         << number_cell(p.particle_steps) << " | " << (within(p, s, 0.05) ? "✓" : "✗") << " |\n";
    }
  }
  md << "\n### Within the tolerance, per knob\n\n"
     << "The cheapest value of each knob (the others at the state's baseline) within the "
        "tolerance on every compared quantity (β_eff: twice it).\n\n"
     << "| state | tolerance | knob | use | it costs (CPU s) | the reference costs |\n"
     << "|---|---|---|---|---|---|\n";
  for (const Recommendation& r : report.recommendations) {
    md << "| " << r.state << " | " << fixed(100 * r.tolerance, 0) << " % | " << name(r.knob)
       << " | ";
    if (r.choice == nullptr) {
      md << "none within it | — | " << number_cell(cost_seconds(*r.reference), 1) << " |\n";
      continue;
    }
    md << r.choice->value_text << " | " << number_cell(cost_seconds(*r.choice), 1) << " | "
       << number_cell(cost_seconds(*r.reference), 1) << " |\n";
  }
  for (const std::string& note : report.notes) md << "\nNote: " << note << "\n";
  return md.str();
}

std::filesystem::path plot_cost(const CostReport& report, const std::filesystem::path& directory) {
  const auto gnuplot = detect_gnuplot();
  if (!gnuplot)
    throw std::runtime_error(
        "gnuplot is not installed: the table is written; apt-get install gnuplot-nox for the "
        "picture");
  const std::filesystem::path png = directory / "cost_error_vs_seconds.png";
  const std::filesystem::path script = directory / "cost_error_vs_seconds.gp";
  // Paths as quoted strings of gnuplot and of the shell: a name never becomes a command.
  auto gp_quoted = [](const std::string& text) {
    std::string out = "'";
    for (char c : text)
      out += c == '\'' ? std::string("''")
                       : std::string(1, static_cast<unsigned char>(c) < 0x20 ? ' ' : c);
    return out + "'";
  };
  std::ostringstream gp;
  gp << "set terminal " << gnuplot->terminal << " noenhanced size 1000,700\nset output "
     << gp_quoted(png.string()) << "\n"
     << "set logscale xy\nset xlabel 'CPU seconds of one run'\nset ylabel '|deviation| of "
        "sigma+ (Bagnold) from the reference'\n"
     << "set yrange [1e-4:1]\nset key below\nset grid\n"
     << "set title \"|deviation| of sigma+ from the knob's most accurate "
        "setting (error bar: its noise), every state\"\n";
  // One point set per knob over every state (a line per state would be a legend of dozens).
  std::ostringstream plots, data;
  int index = 0;
  const std::size_t plus = static_cast<std::size_t>(Quantity::sigma_plus);
  for (Knob knob : kKnobs) {
    std::ostringstream block;
    int points = 0;
    for (const CostSeries& s : report.series) {
      if (s.knob != knob) continue;
      for (const CostPoint& p : s.points) {
        const Estimate& d = p.quantities[plus].deviation;
        if (p.reference || !d.available()) continue;
        // The log axis cannot show 0: floor at 1e-4.
        block << schema::significant(cost_seconds(p), 6) << " "
              << schema::significant(std::max(std::abs(d.mean), 1e-4), 6) << " "
              << schema::significant(std::isfinite(d.error) ? d.error : 0.0, 6) << "\n";
        ++points;
      }
    }
    if (points == 0) continue;
    data << "$d" << index << " << EOD\n" << block.str() << "EOD\n";
    plots << (index ? ", " : "plot ") << "$d" << index
          << " using 1:2:3 with yerrorbars pointsize 1.5 title '" << name(knob) << "'";
    ++index;
  }
  if (index == 0) throw std::runtime_error("no comparable point to plot");
  gp << data.str() << plots.str() << "\n";
  schema::write_output_file(script, "--out", gp.str());
  auto shell_quoted = [](const std::string& text) {
    std::string out = "'";
    for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
  };
  std::string command = shell_quoted(gnuplot->executable.string());
  command.append(" ").append(shell_quoted(script.string())).append(" 2>&1");
  if (std::system(command.c_str()) != 0)
    throw std::runtime_error("gnuplot failed on " + script.string());
  return png;
}

}  // namespace spinshear::planning
