#include "spinshear/analysis/cost_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "spinshear/analysis/collision_statistics.hpp"
#include "spinshear/analysis/plots.hpp"

namespace spinshear::analysis {

const char* name(Knob knob) {
  switch (knob) {
    case Knob::time_step:
      return "dt";
    case Knob::box:
      return "box";
    case Knob::window:
      return "window";
    case Knob::sampling:
      return "sample_interval";
    case Knob::friction:
      return "friction";
  }
  return "?";
}

namespace {

constexpr Knob kKnobs[] = {Knob::time_step, Knob::box, Knob::window, Knob::sampling,
                           Knob::friction};

const char* unit(Knob knob, const RunRecord& run) {
  switch (knob) {
    case Knob::time_step:
      return "t_col";
    case Knob::box:
      return "a";
    case Knob::window:
      return run.gamma_dot > 0 ? "strain" : "t_col";
    case Knob::sampling:
      return "steps";
    case Knob::friction:
      return "rule";
  }
  return "";
}

double knob_value(Knob knob, const RunRecord& r) {
  switch (knob) {
    case Knob::time_step:
      return r.dt;
    case Knob::box:
      return r.box;
    case Knob::window: {
      const double time = static_cast<double>(r.measure_steps) * r.dt;
      return r.gamma_dot > 0 ? time * r.gamma_dot : time;
    }
    // In steps, as campaign files give it: a Δt series then keeps its sample_interval.
    case Knob::sampling:
      return static_cast<double>(r.sample_interval);
    case Knob::friction:
      return r.friction_rule == "capped" ? 0.0 : 1.0;
  }
  return 0;
}

// Larger is more accurate for the box and the window, smaller for Δt and the interval, and the
// capped rule beats the raw sign law.
double accuracy_rank(Knob knob, double value) {
  switch (knob) {
    case Knob::box:
    case Knob::window:
      return value;
    default:
      return -value;
  }
}

bool same(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

std::string text_of(Knob knob, double value) {
  if (knob == Knob::friction) return value == 0.0 ? "capped" : "sign";
  return fmt::format("{:.4g}", value);
}

std::string state_of(const RunRecord& r) {
  if (std::isfinite(r.tau_scaled))
    return fmt::format("nu = {:.4g}, mu = {:.4g}, gamma_dot = {:.4g}, tau_scaled = {:.4g}",
                       r.nu_requested, r.mu, r.gamma_dot, r.tau_scaled);
  return fmt::format("nu = {:.4g}, mu = {:.4g}, gamma_dot = {:.4g}, tau = {:.4g}", r.nu_requested,
                     r.mu, r.gamma_dot, r.tau);
}

Estimate beta_bar_of(const RunRecord& r) {
  if (!r.collisions) return {};
  const ImpactAngleStatistics statistics = impact_angle_statistics({&*r.collisions});
  return {statistics.mean_roughness, statistics.mean_roughness_error};
}

CostPoint::Compared compare(const Estimate& value, const Estimate& reference, bool is_reference) {
  CostPoint::Compared c;
  c.value = value;
  if (!value.available() || !reference.available() || reference.mean == 0.0) return c;
  const double scale = std::abs(reference.mean);
  const double e = std::isfinite(value.error) ? value.error : 0.0;
  const double e_ref = std::isfinite(reference.error) ? reference.error : 0.0;
  if (is_reference) {
    c.relative_error = {0.0, e_ref / scale};
  } else {
    c.relative_error = {std::abs(value.mean - reference.mean) / scale,
                        std::hypot(e, e_ref) / scale};
  }
  return c;
}

Estimate energy_balance_of(const RunRecord& r) {
  const Estimate residual = r.raw("energy_balance_residual");
  const Estimate dissipation = r.raw("dissipation");
  if (!residual.available() || !dissipation.available() || dissipation.mean <= 0) return {};
  return {std::abs(residual.mean) / dissipation.mean, residual.error / dissipation.mean};
}

}  // namespace

CostReport cost_report(const Campaign& campaign, const CostReportOptions& options) {
  CostReport report;
  std::map<std::string, std::vector<const RunRecord*>> states;
  for (const RunRecord& r : campaign.runs) states[state_of(r)].push_back(&r);

  for (const auto& [state, runs] : states) {
    if (runs.size() < 2) {
      report.notes.push_back(state + ": a single run, nothing to compare");
      continue;
    }
    // The baseline: the most common value of every knob.
    std::map<Knob, double> baseline;
    for (Knob knob : kKnobs) {
      std::vector<std::pair<double, int>> counts;
      for (const RunRecord* r : runs) {
        const double v = knob_value(knob, *r);
        auto it = std::find_if(counts.begin(), counts.end(),
                               [&](const auto& c) { return same(c.first, v); });
        if (it == counts.end())
          counts.emplace_back(v, 1);
        else
          ++it->second;
      }
      baseline[knob] =
          std::max_element(counts.begin(), counts.end(), [](const auto& a, const auto& b) {
            return a.second < b.second;
          })->first;
    }
    for (Knob knob : kKnobs) {
      CostSeries series;
      series.state = state;
      series.knob = knob;
      for (const RunRecord* r : runs) {
        bool others_at_baseline = true;
        for (Knob other : kKnobs)
          if (other != knob && !same(knob_value(other, *r), baseline[other]))
            others_at_baseline = false;
        if (!others_at_baseline) continue;
        CostPoint point;
        point.knob = knob;
        point.value = knob_value(knob, *r);
        point.value_text = text_of(knob, point.value);
        point.run = r;
        point.particle_steps = static_cast<double>(r->particles) * static_cast<double>(r->steps);
        point.wall_seconds = r->wall_seconds;
        series.points.push_back(point);
      }
      if (series.points.size() < 2) continue;
      std::sort(series.points.begin(), series.points.end(),
                [knob](const CostPoint& a, const CostPoint& b) {
                  return accuracy_rank(knob, a.value) < accuracy_rank(knob, b.value);
                });
      CostPoint& best = series.points.back();
      best.reference = true;
      const RunRecord& ref = *best.run;
      const Estimate ref_plus = ref.bagnold("sigma_plus"), ref_minus = ref.bagnold("sigma_minus");
      const Estimate ref_g0 = ref.raw("g0"), ref_beta = beta_bar_of(ref);
      for (CostPoint& p : series.points) {
        const RunRecord& r = *p.run;
        p.sigma_plus = compare(r.bagnold("sigma_plus"), ref_plus, p.reference);
        p.sigma_minus = compare(r.bagnold("sigma_minus"), ref_minus, p.reference);
        p.g0 = compare(r.raw("g0"), ref_g0, p.reference);
        p.beta_bar = compare(beta_bar_of(r), ref_beta, p.reference);
        p.energy_balance = energy_balance_of(r);
      }
      report.series.push_back(std::move(series));
    }
  }
  if (report.series.empty())
    throw std::invalid_argument(
        "no state has two runs that differ in one knob (dt, box, window, sample_interval, "
        "friction): "
        "run campaigns/accuracy.toml, or a campaign like it");

  Table& t = report.table;
  t.column("state", "", "nu, mu, gamma_dot and the torque of the series")
      .column("knob", "", "the knob varied: dt, box, window, sample_interval or friction")
      .column("value", "", "its value")
      .column("value_unit", "", "the value's unit: t_col, a, strain, rule")
      .column("reference", "1", "1 for the knob's most accurate setting")
      .column("run_id", "", "the run")
      .column("N", "1", "particles")
      .column("particle_steps", "1", "N x steps of the run")
      .column("wall_seconds", "s", "wall clock of the run (all sessions)");
  const std::pair<const char*, const char*> compared[] = {
      {"sigma_plus_tilde", "sigma_+ / (m gamma_dot^2)"},
      {"sigma_minus_tilde", "sigma_- / (m gamma_dot^2)"},
      {"g0", "contact value of g(r)"},
      {"beta_bar", "mean roughness (physics.md 8)"}};
  for (const auto& [column, description] : compared) {
    t.column_with_error(column, "1", description);
    t.column_with_error(std::string(column) + "_relative_error", "1",
                        std::string("|x - x_ref| / |x_ref| for ") + column);
  }
  t.column_with_error("energy_balance", "1", "|Phi - D| / D of the run");
  for (const CostSeries& s : report.series)
    for (const CostPoint& p : s.points) {
      t.row()
          .set("state", s.state)
          .set("knob", std::string(name(s.knob)))
          .set("value", p.knob == Knob::friction ? Cell{p.value_text} : Cell{p.value})
          .set("value_unit", std::string(unit(s.knob, *p.run)))
          .set("reference", static_cast<std::int64_t>(p.reference))
          .set("run_id", p.run->run_id)
          .set("N", static_cast<std::int64_t>(p.run->particles))
          .set("particle_steps", p.particle_steps)
          .set("wall_seconds", p.wall_seconds)
          .set("energy_balance", p.energy_balance);
      const CostPoint::Compared* values[] = {&p.sigma_plus, &p.sigma_minus, &p.g0, &p.beta_bar};
      for (std::size_t k = 0; k < 4; ++k) {
        t.set(compared[k].first, values[k]->value);
        t.set(std::string(compared[k].first) + "_relative_error", values[k]->relative_error);
      }
      t.run_ids.push_back(p.run->run_id);
    }

  for (const CostSeries& s : report.series)
    for (double tolerance : options.tolerances) {
      Recommendation rec{s.state, s.knob, tolerance, nullptr, &s.points.back()};
      for (const CostPoint& p : s.points) {
        if (!p.sigma_plus.relative_error.available() ||
            p.sigma_plus.relative_error.mean > tolerance)
          continue;
        if (rec.choice == nullptr || p.wall_seconds < rec.choice->wall_seconds) rec.choice = &p;
      }
      report.recommendations.push_back(rec);
    }
  return report;
}

namespace {
std::string percent(const Estimate& e) {
  if (!e.available()) return "—";
  return fmt::format("{:.1f} ± {:.1f} %", 100 * e.mean,
                     100 * (std::isfinite(e.error) ? e.error : 0.0));
}
std::string number(double v) {
  return fmt::format("{:.3g}", v);
}
std::string fixed(double v, int decimals) {
  return fmt::format("{:.{}f}", v, decimals);
}
}  // namespace

std::string cost_markdown(const CostReport& report, const std::string& machine) {
  std::ostringstream md;
  md << "Measured on: " << machine << "\n\n";
  md << "Errors are relative to the most accurate setting of each knob (marked ★), with one "
        "standard error from the block averages of both runs; |Φ − D|/D is each run's own energy "
        "balance. Cost is the run's wall clock on this machine and its particle-steps.\n";
  std::string state;
  for (const CostSeries& s : report.series) {
    if (s.state != state) {
      state = s.state;
      md << "\n### " << state << "\n";
    }
    md << "\n**" << name(s.knob) << "** (" << unit(s.knob, *s.points.front().run) << ")\n\n"
       << "| value | σ̃_+ error | σ̃_− error | g0 error | β̄ error | abs(Φ − D)/D | wall s | "
          "particle-steps |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (const CostPoint& p : s.points)
      md << "| " << p.value_text << (p.reference ? " ★" : "") << " | "
         << percent(p.sigma_plus.relative_error) << " | " << percent(p.sigma_minus.relative_error)
         << " | " << percent(p.g0.relative_error) << " | " << percent(p.beta_bar.relative_error)
         << " | " << percent(p.energy_balance) << " | " << fixed(p.wall_seconds, 1) << " | "
         << number(p.particle_steps) << " |\n";
  }
  md << "\n### Recommendations\n\n"
     << "The cheapest setting of each knob whose σ̃_+ lies within the tolerance of the knob's "
        "most accurate setting (the point estimate; its error bar is shown), the others at the "
        "baseline.\n\n"
     << "| state | tolerance on σ̃_+ | knob | use | its error | it costs | the reference costs |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const Recommendation& r : report.recommendations) {
    md << "| " << r.state << " | " << fixed(100 * r.tolerance, 0) << " % | " << name(r.knob)
       << " | ";
    if (r.choice == nullptr) {
      md << "none within it | — | — | " << fixed(r.reference->wall_seconds, 1) << " s |\n";
      continue;
    }
    md << r.choice->value_text << " | " << percent(r.choice->sigma_plus.relative_error) << " | "
       << fixed(r.choice->wall_seconds, 1) << " s, " << number(r.choice->particle_steps)
       << " particle-steps | " << fixed(r.reference->wall_seconds, 1) << " s |\n";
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
  std::ofstream gp(script);
  std::string states;
  for (const CostSeries& s : report.series)
    if (states.find(s.state) == std::string::npos) states += (states.empty() ? "" : "; ") + s.state;
  gp << "set terminal " << gnuplot->terminal << " noenhanced size 1000,700\nset output '"
     << png.string() << "'\n"
     << "set logscale xy\nset xlabel 'wall seconds of the run'\nset ylabel 'relative error of "
        "sigma+ (Bagnold)'\n"
     << "set yrange [1e-4:1]\nset key below\nset grid\n"
     << "set title \"What accuracy costs: each knob against its most accurate setting (not "
        "drawn)\\n"
     << states << "\"\n";
  std::ostringstream plots, data;
  int index = 0;
  for (const CostSeries& s : report.series) {
    std::ostringstream block;
    int points = 0;
    for (const CostPoint& p : s.points) {
      if (p.reference || !p.sigma_plus.relative_error.available()) continue;
      // The log axis cannot show 0: floor at 1e-4.
      block << p.wall_seconds << " " << std::max(p.sigma_plus.relative_error.mean, 1e-4) << " "
            << p.sigma_plus.relative_error.error << " \"" << p.value_text << "\"\n";
      ++points;
    }
    if (points == 0) continue;
    data << "$d" << index << " << EOD\n" << block.str() << "EOD\n";
    plots << (index ? ", " : "plot ") << "$d" << index << " using 1:2:3 with yerrorlines title '"
          << name(s.knob) << (report.series.size() > 5 ? " (" + s.state + ")" : std::string())
          << "', $d" << index << " using 1:2:4 with labels offset 1.5,0.8 notitle";
    ++index;
  }
  if (index == 0) throw std::runtime_error("no comparable point to plot");
  gp << data.str() << plots.str() << "\n";
  gp.close();
  std::string command = "'";  // built by appends: GCC 12 misreads a chain of + here
  command.append(gnuplot->executable.string())
      .append("' '")
      .append(script.string())
      .append("' 2>&1");
  if (std::system(command.c_str()) != 0)
    throw std::runtime_error("gnuplot failed on " + script.string());
  return png;
}

}  // namespace spinshear::analysis
