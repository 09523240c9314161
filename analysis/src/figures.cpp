#include "spinshear/analysis/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "figures/figure_tools.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/output_file.hpp"
#include "spinshear/version.hpp"

namespace spinshear::analysis {

namespace {

using namespace figure_tools;
using schema::significant;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Table

Table& Table::column(std::string name, std::string unit, std::string description) {
  for (const Column& c : columns_)
    if (c.name == name) throw std::logic_error("table " + name_ + ": column " + name + " twice");
  columns_.push_back({std::move(name), std::move(unit), std::move(description)});
  for (auto& r : rows_) r.resize(columns_.size());
  return *this;
}

Table& Table::column_with_error(const std::string& name, const std::string& unit,
                                const std::string& description) {
  column(name, unit, description);
  return column(name + "_err", unit, "standard error of " + name);
}

Table& Table::row() {
  rows_.emplace_back(columns_.size());
  return *this;
}

std::size_t Table::index(std::string_view column) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i].name == column) return i;
  throw std::out_of_range("table " + name_ + " has no column " + std::string(column));
}

bool Table::has_column(std::string_view column) const {
  return std::any_of(columns_.begin(), columns_.end(),
                     [&](const Column& c) { return c.name == column; });
}

Table& Table::set(std::string_view column, Cell value) {
  if (rows_.empty()) throw std::logic_error("table " + name_ + ": set before row()");
  if (const double* x = std::get_if<double>(&value); x && !std::isfinite(*x))
    value = std::monostate{};
  rows_.back()[index(column)] = std::move(value);
  return *this;
}

Table& Table::set(std::string_view column, const Estimate& value) {
  set(column, Cell{value.mean});
  set(std::string(column) + "_err", value.available() ? Cell{value.error} : Cell{});
  return *this;
}

double Table::number(std::size_t row, std::string_view column) const {
  const Cell& cell = rows_.at(row).at(index(column));
  if (const double* x = std::get_if<double>(&cell)) return *x;
  if (const std::int64_t* n = std::get_if<std::int64_t>(&cell)) return static_cast<double>(*n);
  return kNaN;
}

// ---------------------------------------------------------------------------------------------
// Study

const Cell& Table::cell(std::size_t row, std::string_view column) const {
  return rows_.at(row).at(index(column));
}

std::vector<const SeriesAnalysis*> Study::series_with(const State& wanted) const {
  std::vector<const SeriesAnalysis*> found;
  for (const SeriesAnalysis& a : analyses) {
    const bool all = std::all_of(wanted.begin(), wanted.end(), [&](const auto& entry) {
      const auto& [column, value] = entry;
      const auto it = a.state.find(column);
      if (it == a.state.end()) return false;
      const auto* x = std::get_if<double>(&value);
      const auto* y = std::get_if<double>(&it->second);
      if (x && y) {
        const double tolerance = column == "nu_requested" ? options.match.nu_tolerance
                                 : column == "mu"         ? options.match.mu_tolerance
                                                          : 1e-9 * std::max(1.0, std::abs(*x));
        return matches(*y, *x, tolerance);
      }
      return value == it->second;
    });
    if (all) found.push_back(&a);
  }
  return found;
}

namespace {

// The columns beyond ν and μ that tell the study's series apart, and e when damped.
std::vector<std::string> named_columns(const std::vector<SeriesAnalysis>& analyses) {
  std::vector<std::string> named;
  for (const schema::Parameter* p : schema::state_parameters()) {
    const std::string& column = p->column;
    if (column == "nu_requested" || column == "mu" || is_abscissa(column)) continue;
    bool differs = false, damped = false;
    for (const SeriesAnalysis& a : analyses) {
      const auto it = a.state.find(column);
      const auto first = analyses.front().state.find(column);
      if (it == a.state.end() || first == analyses.front().state.end()) continue;
      differs = differs || !schema::same_value(it->second, first->second);
      damped = damped || (column == "restitution" && it->second != schema::ParameterValue(1.0));
    }
    if (differs || damped) named.push_back(column);
  }
  return named;
}
}  // namespace

Study make_study(const Campaign& campaign, const FigureOptions& options) {
  Study s;
  s.campaign = &campaign;
  s.options = options;
  // The --nu / --mu selection: a run belongs to a chosen series or is left out, with a notice.
  std::vector<RunRecord> chosen;
  std::size_t left_out = 0;
  for (const RunRecord& r : campaign.runs) {
    const bool nu_ok =
        options.nu.empty() || std::any_of(options.nu.begin(), options.nu.end(), [&](double nu) {
          return matches(r.nu_requested, nu, options.match.nu_tolerance);
        });
    const bool mu_ok =
        options.mu.empty() || std::any_of(options.mu.begin(), options.mu.end(), [&](double mu) {
          return matches(r.mu, mu, options.match.mu_tolerance);
        });
    if (nu_ok && mu_ok) {
      chosen.push_back(r);
    } else {
      ++left_out;
    }
  }
  if (left_out > 0)
    s.notices.push_back(std::to_string(left_out) + " run(s) outside the chosen" +
                        (options.nu.empty() ? "" : " nu " + set_text(options.nu)) +
                        (options.mu.empty() ? "" : " mu " + set_text(options.mu)) + " left out");
  s.selected_runs = std::move(chosen);
  s.points = group_replicas(s.selected_runs);
  s.series = group_series(s.points, options.match);
  for (const Series& series : s.series) s.analyses.push_back(analyse_series(series));
  s.named = named_columns(s.analyses);
  for (SeriesAnalysis& a : s.analyses) a.named = s.named;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Per-run table

namespace {
// physics.md §13: g0 from the run's collisions (rows started in its window) and T_t. The error
// counts the collisions as Poisson events and adds T_t's; collisions that cluster in time make
// it larger than that.
Estimate enskog_contact_value(const RunRecord& r) {
  const double window = static_cast<double>(r.measure_steps) * r.dt;
  const Estimate T_t = r.raw("T_t");
  if (!r.collisions || r.collisions->total == 0 || !(window > 0.0) || !T_t.available()) return {};
  const double collisions = static_cast<double>(r.collisions->total);
  const double n = static_cast<double>(r.particles) / (r.box * r.box);
  const double rate = collisions / (static_cast<double>(r.particles) * window);
  Estimate e;
  e.mean = analysis::enskog_contact_value(rate, n, T_t.mean);
  const double relative_T = T_t.error / T_t.mean;
  e.error = e.mean * std::sqrt(1.0 / collisions + 0.25 * relative_T * relative_T);
  return e;
}
}  // namespace

Table runs_table(const Study& study) {
  Table t("runs", "every complete run: parameters and results with their standard errors");
  t.column("run_id", "-", "runs.run_id: the run's identity (hash of its canonical parameters)");
  t.column("file", "-", "the store file the run was read from");
  key_columns(t, study, "realised area fraction");
  t.column("gamma_dot", "1/t", "shear rate");
  t.column("tau", "1/t^2", "external torque tau~");
  t.column("tau_scaled", "1", "tau~ / gamma_dot^2");
  // Every other parameter of the run's state (the registry's), and its windows.
  for (const schema::Parameter* p : schema::state_parameters()) state_column(t, p->column);
  t.column("warmup_steps", "steps", "warm-up before the window");
  t.column("measure_steps", "steps", "the measurement window");
  t.column("replica", "1", "replica number");
  t.column("N", "1", "particles");
  t.column_with_error("r", "1", "spin mismatch r = R / gamma_dot");
  t.column_with_error("sigma_plus_tilde", "1", "sigma_+ / (m gamma_dot^2)");
  t.column_with_error("sigma_minus_tilde", "1", "sigma_- / (m gamma_dot^2)");
  t.column_with_error("sigma_plus_kinetic_tilde", "1", "kinetic part of sigma~_+");
  t.column_with_error("sigma_plus_contact_tilde", "1", "contact part of sigma~_+");
  t.column_with_error("p_tilde", "1", "pressure p / (m gamma_dot^2)");
  t.column_with_error("p_contact_tilde", "1", "contact pressure p_c / (m gamma_dot^2)");
  t.column_with_error("Phi_tilde", "1", "dissipation function Phi / (m gamma_dot^3)");
  t.column_with_error("D_tilde", "1", "friction power D / (m gamma_dot^3)");
  t.column_with_error("T_t_tilde", "1", "T_t / (a gamma_dot)^2");
  t.column_with_error("T_r_tilde", "1", "T_r / (a gamma_dot)^2");
  t.column_with_error("sigma_plus", "m/t^2", "sigma_+ (raw)");
  t.column_with_error("sigma_minus", "m/t^2", "sigma_- (raw)");
  t.column_with_error("pressure", "m/t^2", "p (raw)");
  t.column_with_error("T_t", "a^2/t^2", "translational temperature <C.C>/2");
  t.column_with_error("T_r", "a^2/t^2", "rotational temperature (I/m)<W^2>");
  t.column_with_error("R", "1/t", "spin mismatch R = gamma_dot/2 + <omega>");
  t.column_with_error("Z", "1", "coordination number");
  t.column_with_error("g0", "1",
                      "contact value of g(r), its window following the contact peak (summaries; "
                      "g0_fit with --g0 fit)");
  t.column("g0_window", "a", "window of g0's fit (run_results)");
  t.column("g0_peak_width", "a", "half width of the contact peak (empty: no peak)");
  t.column_with_error("g0_fit", "1", "contact value by the fixed window g0_fit_width (summaries)");
  t.column_with_error("g0_gr", "1",
                      "the fixed-window fit refitted from the pair_distribution table");
  t.column_with_error("g0_enskog", "1",
                      "contact value from the collision rate: collisions / (N t) = n 2a g0 "
                      "sqrt(pi T_t / m) (physics.md §13; with recorded collisions)");
  t.column("collisions", "1", "collision rows of the run");
  t.column_with_error("beta_bar", "1",
                      "integral of beta(theta) P(theta) over the run's collisions");
  t.column("converged", "1", "1 when every block average reached its plateau");
  t.column("warmup_strain", "1", "the warm-up the window started after (gamma_dot t)");
  t.column("warmup_auto", "1", "1 when the drift test chose the warm-up (warmup_strain = auto)");
  t.column("stationary", "1",
           "1 when sigma_+, p and T_t pass the drift test of physics.md §13 (empty: untested)");
  t.column("sigma_plus_drift_z", "1",
           "sigma_+: (last third - first third of the window) / its standard error");
  t.column("pressure_drift_z", "1", "the same for p");
  t.column("T_t_drift_z", "1", "the same for T_t");
  t.column("g0_drift_z", "1", "the same for g0");
  t.column("not_stationary", "-", "every observable whose window drifts (|z| > 3), ';'-separated");
  t.column("max_overlap", "a", "largest overlap at any sample");
  t.column("profile_deviation", "1", "rms (v_x(y) - affine) / (gamma_dot L / 2)");
  // In the grid's order: ν, μ, γ̇, τ̃, the other state parameters, the replica.
  std::vector<const RunRecord*> runs;
  for (const RunRecord& r : study.selected_runs) runs.push_back(&r);
  std::stable_sort(runs.begin(), runs.end(), [](const RunRecord* a, const RunRecord* b) {
    const auto x = std::make_tuple(a->nu_requested, a->mu, a->gamma_dot, a->tau);
    const auto y = std::make_tuple(b->nu_requested, b->mu, b->gamma_dot, b->tau);
    if (x != y) return x < y;
    if (state_before(a->state, b->state)) return true;
    if (state_before(b->state, a->state)) return false;
    return a->replica < b->replica;
  });
  for (const RunRecord* run : runs) {
    const RunRecord& r = *run;
    t.row()
        .set("run_id", r.run_id)
        .set("file", r.file.string())
        .set("nu_requested", r.nu_requested)
        .set("nu", r.nu)
        .set("mu", r.mu)
        .set("gamma_dot", r.gamma_dot)
        .set("tau", r.tau)
        .set("tau_scaled", r.tau_scaled)
        .set("warmup_steps", static_cast<std::int64_t>(r.warmup_steps))
        .set("measure_steps", static_cast<std::int64_t>(r.measure_steps))
        .set("replica", static_cast<std::int64_t>(r.replica))
        .set("N", static_cast<std::int64_t>(r.particles))
        .set("r", r.bagnold("R"))
        .set("sigma_plus_tilde", r.bagnold("sigma_plus"))
        .set("sigma_minus_tilde", r.bagnold("sigma_minus"))
        .set("sigma_plus_kinetic_tilde", r.bagnold("sigma_plus_kinetic"))
        .set("sigma_plus_contact_tilde", r.bagnold("sigma_plus_contact"))
        .set("p_tilde", r.bagnold("pressure"))
        .set("p_contact_tilde", r.bagnold("pressure_contact"))
        .set("Phi_tilde", r.bagnold("Phi"))
        .set("D_tilde", r.bagnold("dissipation"))
        .set("T_t_tilde", r.bagnold("T_t"))
        .set("T_r_tilde", r.bagnold("T_r"))
        .set("sigma_plus", r.raw("sigma_plus"))
        .set("sigma_minus", r.raw("sigma_minus"))
        .set("pressure", r.raw("pressure"))
        .set("T_t", r.raw("T_t"))
        .set("T_r", r.raw("T_r"))
        .set("R", r.raw("R"))
        .set("Z", r.raw("Z"))
        .set("g0", r.raw("g0"))
        .set("g0_window", r.g0_window)
        .set("g0_peak_width", r.g0_peak_width)
        .set("g0_fit", r.raw("g0_fit"))
        .set("max_overlap", r.max_overlap)
        .set("profile_deviation", r.profile_deviation)
        .set("warmup_strain",
             static_cast<double>(r.warmup_steps) * r.dt * r.gamma_dot)  // 0 unsheared
        .set("warmup_auto", std::int64_t{r.warmup_auto ? 1 : 0});
    if (const auto stationary = r.stationary())
      t.set("stationary", std::int64_t{*stationary ? 1 : 0});
    for (const char* name : {"sigma_plus", "pressure", "T_t", "g0"})
      if (const SummaryValue* value = r.summary(name))
        t.set(std::string(name) + "_drift_z", value->drift_z);
    std::string drifting;
    for (const std::string& name : r.drifting()) drifting += (drifting.empty() ? "" : ";") + name;
    t.set("not_stationary", drifting);
    key_cells(t, r.nu_requested, r.nu, r.mu, r.state);
    if (r.g0_pair_distribution)
      t.set("g0_gr", Estimate{r.g0_pair_distribution->g0, r.g0_pair_distribution->g0_error});
    if (r.collisions) {
      const auto s = impact_angle_statistics({&*r.collisions});
      t.set("collisions", static_cast<std::int64_t>(r.collisions->total))
          .set("beta_bar", Estimate{s.mean_roughness, s.mean_roughness_error});
      t.set("g0_enskog", enskog_contact_value(r));
    }
    bool converged = true;
    for (const auto& [name, value] : r.summaries) converged = converged && value.converged;
    t.set("converged", std::int64_t{converged ? 1 : 0});
    t.run_ids.push_back(r.run_id);
  }
  return t;
}

// ---------------------------------------------------------------------------------------------
// The figures: what each needs is said once, here, in terms of the user's data.

const std::vector<FigureDescription>& figure_descriptions() {
  static const std::vector<FigureDescription> all = {
      {1, "Bagnold collapse: sigma~_+ and sigma~_- vs r per (nu, mu) at several shear rates",
       "sheared runs of one (nu, mu) at two or more shear rates gamma_dot", &figure1},
      {2, "g0 vs nu at R = 0 with the low-density line; p~ and g0 vs |nu - nu_J|",
       "runs without torque (tau = 0) at any nu, with g(r) recorded (for g0) or sheared (for p~)",
       &figure2},
      {3, "P(n_int): interference-number distribution at R = 0",
       "runs without torque (tau = 0) with recorded collisions ([record] collisions = true)",
       &figure3},
      {4, "beta(theta), Delta beta(theta) and P(theta) per (nu, mu) with the reference curves",
       "runs with recorded collisions ([record] collisions = true) at any (nu, mu)", &figure4},
      {5, "beta_bar and beta_eff +- Delta beta per (nu, mu)",
       "at some (nu, mu), runs with recorded collisions (beta_bar) or sheared runs with g(r) "
       "recorded (beta_eff)",
       &figure5},
      {6,
       "sigma~_+^(c), sigma~_+^(k) and -sigma~_- vs -r: simulation and Lun's theory with beta_bar "
       "and beta_eff",
       "sheared runs (gamma_dot > 0) at any (nu, mu), with collisions for beta_bar and g(r) for "
       "the theory",
       &figure6},
      {7,
       "Phi~ vs -r per torque sweep: simulation, fit A + B r^2 and Kanatani's Phi_K (contacts "
       "sliding at the affine slip)",
       "a torque sweep: sheared runs of one (nu, mu) at two or more torques tau_scaled", &figure7},
      {8,
       "sigma~_+ and -sigma~_- vs -r per torque sweep: simulation, direct fits, Kanatani's "
       "decomposition",
       "a torque sweep: sheared runs of one (nu, mu) at two or more torques tau_scaled", &figure8},
      {9, "structure: hexatic order |psi6| and coordination number Z vs nu",
       "runs whose samples hold the hexatic order (psi6_local), i.e. stored by this spinshear",
       &figure9},
  };
  return all;
}

std::vector<Figure> build_figures(const Study& study) {
  std::vector<Figure> figures;
  for (const FigureDescription& d : figure_descriptions()) figures.push_back(d.build(study));
  return figures;
}

// ---------------------------------------------------------------------------------------------
// CSV

std::string csv_text(const Table& table, const std::vector<std::filesystem::path>& sources) {
  std::ostringstream out;
  out << "# spinshear " << table.name() << ": " << table.title() << "\n";
  out << "# code_version: " << code_version() << "\n";
  std::vector<std::string> files;
  for (const auto& s : sources) files.push_back(s.string());
  out << "# source: " << join(files, ", ") << "\n";
  out << "# runs (" << table.run_ids.size() << "): " << join(table.run_ids, " ") << "\n";
  for (const auto& note : table.notes) out << "# note: " << note << "\n";
  // Units on a comment line of their own, in column order, so that the header holds plain
  // names: pandas.read_csv(file, comment='#') reads the table as it is.
  out << "# units: ";
  for (std::size_t i = 0; i < table.columns().size(); ++i)
    out << (i ? "," : "") << table.columns()[i].unit;
  out << "\n";
  out << "# columns: *_err is the standard error of the column before it; empty = not available; "
         "units on the line above (docs/analysis.md)\n";
  for (std::size_t i = 0; i < table.columns().size(); ++i)
    out << (i ? "," : "") << table.columns()[i].name;
  out << "\n";
  for (const auto& row : table.rows()) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out << ",";
      const Cell& cell = row[i];
      if (const double* x = std::get_if<double>(&cell)) {
        out << significant(*x, 10);
      } else if (const std::int64_t* n = std::get_if<std::int64_t>(&cell)) {
        out << *n;
      } else if (const std::string* s = std::get_if<std::string>(&cell)) {
        if (s->find_first_of(",\"\n") == std::string::npos) {
          out << *s;
        } else {
          out << '"';
          for (char ch : *s) out << (ch == '"' ? "\"\"" : std::string(1, ch));
          out << '"';
        }
      }
    }
    out << "\n";
  }
  return out.str();
}

std::filesystem::path write_csv(const Table& table, const std::filesystem::path& directory,
                                const std::vector<std::filesystem::path>& sources) {
  const auto path = directory / (table.name() + ".csv");
  // Whole or not at all, and never over a store (a database named figure1.csv, a link to one).
  schema::write_output_file(path, "--out", csv_text(table, sources), sources);
  return path;
}

}  // namespace spinshear::analysis
