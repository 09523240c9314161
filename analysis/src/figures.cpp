#include "spinshear/analysis/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "spinshear/analysis/kanatani.hpp"
#include "spinshear/analysis/reference_curves.hpp"
#include "spinshear/analysis/theory.hpp"
#include "spinshear/version.hpp"

namespace spinshear::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string number_text(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", x);
  return text;
}

// "0.7" for messages and comment lines.
std::string short_text(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

std::string set_text(const std::vector<double>& values) {
  std::vector<std::string> items;
  for (double v : values) items.push_back(short_text(v));
  return "{" + join(items, ", ") + "}";
}

Cell count_cell(std::size_t n) {
  return static_cast<std::int64_t>(n);
}

void add_run_ids(Table& table, const std::vector<std::string>& ids) {
  for (const auto& id : ids)
    if (std::find(table.run_ids.begin(), table.run_ids.end(), id) == table.run_ids.end())
      table.run_ids.push_back(id);
}

void add_run_ids(Table& table, const RunPoint& point) {
  add_run_ids(table, point.run_ids());
}

// The key of every figure's rows: which (ν, μ) a row belongs to.
void key_columns(Table& t, const char* nu_description) {
  t.column("nu_requested", "1", "area fraction asked for");
  t.column("nu", "1", nu_description);
  t.column("mu", "1", "friction coefficient");
}

Table& key_cells(Table& t, double nu_requested, double nu, double mu) {
  return t.set("nu_requested", nu_requested).set("nu", nu).set("mu", mu);
}

// The parameter columns every point table starts with.
void point_columns(Table& t) {
  t.column("nu_requested", "1", "area fraction asked for (runs.nu_requested): the matching key");
  t.column("nu", "1", "realised area fraction N pi a^2 / L^2, mean over the replicas");
  t.column("mu", "1", "friction coefficient");
  t.column("gamma_dot", "1/t", "shear rate");
  t.column("tau_scaled", "1", "torque tau~ / gamma_dot^2");
  t.column("replicas", "1", "runs averaged into the row");
}

void point_cells(Table& t, const RunPoint& p) {
  key_cells(t, p.nu_requested, p.nu, p.mu)
      .set("gamma_dot", p.gamma_dot)
      .set("tau_scaled", p.sheared() ? Cell{p.tau / (p.gamma_dot * p.gamma_dot)} : Cell{})
      .set("replicas", count_cell(p.runs.size()));
}

Estimate negated(Estimate e) {
  e.mean = -e.mean;
  return e;
}

// Variance of a linear combination c·θ of fitted coefficients.
double combination_error(const LinearFit& fit, const std::vector<double>& c) {
  double variance = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = 0; j < c.size(); ++j) variance += c[i] * c[j] * fit.covariance_at(i, j);
  return std::sqrt(std::max(0.0, variance));
}

struct Target {
  double nu, mu;
};

std::string target_text(const Target& t) {
  return "nu = " + short_text(t.nu) + ", mu = " + short_text(t.mu);
}

// The series of the targets that have sheared points, and notes for those that have none.
std::vector<const SeriesAnalysis*> sheared_targets(const Study& study,
                                                   const std::vector<Target>& targets,
                                                   Figure& figure) {
  std::vector<const SeriesAnalysis*> found;
  for (const Target& target : targets) {
    const SeriesAnalysis* a = study.find(target.nu, target.mu);
    if (a && !a->sheared.empty()) {
      found.push_back(a);
    } else {
      figure.notes.push_back("no sheared runs at " + target_text(target) +
                             ": that panel is missing");
    }
  }
  return found;
}

std::optional<LunStresses> lun_or_note(const RunPoint& p, double beta, const char* which,
                                       std::vector<std::string>& notes) {
  std::string why;
  try {
    auto s = lun_bagnold_stresses(p, beta, &why);
    if (!s)
      notes.push_back("nu = " + short_text(p.nu_requested) + ", mu = " + short_text(p.mu) +
                      ", tau_scaled = " + short_text(p.tau / (p.gamma_dot * p.gamma_dot)) +
                      ": no theory with " + which + ": " + why);
    return s;
  } catch (const std::invalid_argument& error) {
    notes.push_back("nu = " + short_text(p.nu_requested) + ", mu = " + short_text(p.mu) +
                    ": no theory with " + which + " = " + short_text(beta) + ": " + error.what());
    return std::nullopt;
  }
}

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

const SeriesAnalysis* Study::find(double nu, double mu) const {
  for (const SeriesAnalysis& a : analyses)
    if (matches(a.nu_requested, nu, options.match.nu_tolerance) &&
        matches(a.mu, mu, options.match.mu_tolerance))
      return &a;
  return nullptr;
}

Study make_study(const Campaign& campaign, const FigureOptions& options) {
  Study s;
  s.campaign = &campaign;
  s.options = options;
  s.points = group_replicas(campaign.runs);
  s.series = group_series(s.points, options.match);
  for (const Series& series : s.series) s.analyses.push_back(analyse_series(series));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Per-run table

Table runs_table(const Study& study) {
  Table t("runs", "every complete run: parameters and results with their standard errors");
  t.column("run_id", "-", "runs.run_id: the run's identity (hash of its canonical parameters)");
  t.column("file", "-", "the store file the run was read from");
  key_columns(t, "realised area fraction");
  t.column("gamma_dot", "1/t", "shear rate");
  t.column("tau", "1/t^2", "external torque tau~");
  t.column("tau_scaled", "1", "tau~ / gamma_dot^2");
  t.column("box", "a", "box side L");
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
  t.column_with_error("g0", "1", "contact value of g(r) (summaries: engine's per-sample fit)");
  t.column_with_error("g0_gr", "1", "contact value refitted from the pair_distribution table");
  t.column("collisions", "1", "collision rows of the run");
  t.column_with_error("beta_bar", "1",
                      "integral of beta(theta) P(theta) over the run's collisions");
  t.column("converged", "1", "1 when every block average reached its plateau");
  t.column("max_overlap", "a", "largest overlap at any sample");
  t.column("profile_deviation", "1", "rms (v_x(y) - affine) / (gamma_dot L / 2)");
  for (const RunRecord& r : study.campaign->runs) {
    t.row()
        .set("run_id", r.run_id)
        .set("file", r.file.string())
        .set("nu_requested", r.nu_requested)
        .set("nu", r.nu)
        .set("mu", r.mu)
        .set("gamma_dot", r.gamma_dot)
        .set("tau", r.tau)
        .set("tau_scaled", r.tau_scaled)
        .set("box", r.box)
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
        .set("max_overlap", r.max_overlap)
        .set("profile_deviation", r.profile_deviation);
    if (r.g0_pair_distribution)
      t.set("g0_gr", Estimate{r.g0_pair_distribution->g0, r.g0_pair_distribution->g0_error});
    if (r.collisions) {
      const auto s = impact_angle_statistics({&*r.collisions});
      t.set("collisions", static_cast<std::int64_t>(r.collisions->total))
          .set("beta_bar", Estimate{s.mean_roughness, s.mean_roughness_error});
    }
    bool converged = true;
    for (const auto& [name, value] : r.summaries) converged = converged && value.converged;
    t.set("converged", std::int64_t{converged ? 1 : 0});
    t.run_ids.push_back(r.run_id);
  }
  return t;
}

// ---------------------------------------------------------------------------------------------
// Figure 1: Bagnold collapse

Figure figure1(const Study& study) {
  Figure f;
  f.number = 1;
  f.title =
      "Bagnold collapse: sigma~_+ and sigma~_- vs r at nu = 0.7, mu = 0.3 for several gamma_dot";
  const std::string needs =
      "figure 1 needs runs at mu = 0.3, nu = 0.7 and gamma_dot in {0.5,1,2}e-3";
  const SeriesAnalysis* a = study.find(0.7, 0.3);
  if (!a || a->sheared.empty()) {
    f.skipped = needs + "; found none";
    return f;
  }
  std::vector<double> rates;
  for (const RunPoint* p : a->sheared)
    if (std::none_of(rates.begin(), rates.end(),
                     [&](double g) { return std::abs(g - p->gamma_dot) <= 1e-12; }))
      rates.push_back(p->gamma_dot);
  std::sort(rates.begin(), rates.end());
  if (rates.size() < 2) {
    f.skipped = needs + " (at least two shear rates, to show the collapse); found gamma_dot = " +
                set_text(rates) + " only";
    return f;
  }
  std::vector<double> missing;
  for (double g : {0.5e-3, 1e-3, 2e-3})
    if (std::none_of(rates.begin(), rates.end(), [&](double x) { return std::abs(x - g) <= 1e-9; }))
      missing.push_back(g);
  if (!missing.empty())
    f.notes.push_back("the study's shear rates " + set_text(missing) +
                      " are missing; found gamma_dot = " + set_text(rates));
  Table t("figure1", f.title);
  point_columns(t);
  t.column_with_error("r", "1", "spin mismatch r = R / gamma_dot");
  t.column_with_error("sigma_plus_tilde", "1", "sigma_+ / (m gamma_dot^2)");
  t.column_with_error("sigma_minus_tilde", "1", "sigma_- / (m gamma_dot^2)");
  for (const RunPoint* p : a->sheared) {
    t.row();
    point_cells(t, *p);
    t.set("r", p->bagnold("R"))
        .set("sigma_plus_tilde", p->bagnold("sigma_plus"))
        .set("sigma_minus_tilde", p->bagnold("sigma_minus"));
    add_run_ids(t, *p);
  }
  t.notes = f.notes;
  f.tables.push_back(std::move(t));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Figure 2: g0 and the approach to jamming

Figure figure2(const Study& study) {
  Figure f;
  f.number = 2;
  f.title = "g0 vs nu at R = 0 with the low-density line; p~ and g0 vs |nu - nu_J|";
  std::vector<const RunPoint*> untorqued;
  for (const RunPoint& p : study.points)
    if (!p.torqued() &&
        (p.raw("g0").available() || (p.sheared() && p.bagnold("pressure").available())))
      untorqued.push_back(&p);
  if (untorqued.empty()) {
    f.skipped =
        "figure 2 needs runs without torque (tau = 0) at any nu, with g(r) recorded (for g0) or "
        "sheared (for p~); found none";
    return f;
  }
  std::sort(untorqued.begin(), untorqued.end(), [](const RunPoint* a, const RunPoint* b) {
    return std::tie(a->mu, a->gamma_dot, a->nu) < std::tie(b->mu, b->gamma_dot, b->nu);
  });
  const std::string line_note =
      "g0_low_density = 1 + nu (8/3 - 2 sqrt(3)/pi): the corrected coefficient (physics.md §9; the "
      "seed paper prints 8/3 - sqrt(3)/pi), for elastic frictionless disks at equilibrium";

  Table g("figure2_g0", "g0 vs nu at R = 0 (tau = 0) with the low-density line");
  key_columns(g, "realised area fraction");
  g.column("gamma_dot", "1/t", "shear rate (0: unsheared equilibrium)");
  g.column("replicas", "1", "runs averaged into the row");
  g.column_with_error("g0", "1", "contact value of g(r) (summaries)");
  g.column_with_error("g0_gr", "1", "contact value refitted from the pair_distribution table");
  g.column("g0_low_density", "1", "1 + nu (8/3 - 2 sqrt(3)/pi) at the realised nu");
  for (const RunPoint* p : untorqued) {
    key_cells(g.row(), p->nu_requested, p->nu, p->mu)
        .set("gamma_dot", p->gamma_dot)
        .set("replicas", count_cell(p->runs.size()))
        .set("g0", p->raw("g0"))
        .set("g0_gr", p->g0_pair_distribution())
        .set("g0_low_density", low_density_contact_value(p->nu));
    add_run_ids(g, *p);
  }
  g.notes.push_back(line_note);
  f.tables.push_back(std::move(g));

  const double nu_j = study.options.nu_jamming;
  Table j("figure2_jamming", "p~ and g0 vs |nu - nu_J| at R = 0, nu_J = " + short_text(nu_j));
  key_columns(j, "realised area fraction");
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
    key_cells(j.row(), p->nu_requested, p->nu, p->mu)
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
  if (!j.rows().empty()) {
    f.tables.push_back(std::move(j));
  } else {
    f.notes.push_back("no sheared run without torque: the p~ vs |nu - nu_J| panel is missing");
  }
  return f;
}

// ---------------------------------------------------------------------------------------------
// Figure 3: P(n_int)

Figure figure3(const Study& study) {
  Figure f;
  f.number = 3;
  f.title = "P(n_int): interference-number distribution at R = 0";
  Table t("figure3", f.title);
  key_columns(t, "realised area fraction (mean over the runs)");
  t.column("n_int", "1", "interference number");
  t.column("collisions", "1", "collisions with this n_int");
  t.column_with_error("P", "1", "probability of n_int (binomial error)");
  for (const Target target : {Target{0.1, 0.3}, Target{0.7, 0.3}, Target{0.8, 0.3},
                              Target{0.1, 0.8}, Target{0.7, 0.8}, Target{0.8, 0.8}}) {
    const SeriesAnalysis* a = study.find(target.nu, target.mu);
    std::vector<const RunCollisions*> collisions;
    std::vector<std::string> ids;
    double nu = 0.0;
    if (a) {
      for (const RunPoint* p : a->points) {
        if (p->torqued()) continue;
        for (const RunRecord* r : p->runs)
          if (r->collisions) {
            collisions.push_back(&*r->collisions);
            ids.push_back(r->run_id);
            nu += r->nu;
          }
      }
    }
    const auto d = interference_distribution(collisions);
    if (d.collisions == 0) {
      f.notes.push_back("no collisions recorded without torque at " + target_text(target) +
                        ": that curve is missing");
      continue;
    }
    nu /= static_cast<double>(collisions.size());
    for (const InterferenceBin& bin : d.bins) {
      key_cells(t.row(), a->nu_requested, nu, a->mu)
          .set("n_int", bin.interference)
          .set("collisions", static_cast<std::int64_t>(bin.collisions))
          .set("P", Estimate{bin.probability, bin.probability_error});
    }
    add_run_ids(t, ids);
  }
  if (t.rows().empty()) {
    f.skipped =
        "figure 3 needs runs without torque (tau = 0) with recorded collisions at nu in "
        "{0.1, 0.7, 0.8} and mu = 0.3 (and 0.8); found none";
    f.notes.clear();
    return f;
  }
  t.notes = f.notes;
  f.tables.push_back(std::move(t));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Figure 4: β̄(ϑ), Δβ(ϑ), P(ϑ)

Figure figure4(const Study& study) {
  Figure f;
  f.number = 4;
  f.title = "beta(theta), Delta beta(theta) and P(theta) per (nu, mu) with the reference curves";
  const double spin_ratio = study.options.spin_ratio;
  Table t("figure4", f.title);
  key_columns(t, "realised area fraction (mean over the series)");
  t.column("theta_lower", "rad", "lower edge of the impact-angle bin");
  t.column("theta_upper", "rad", "upper edge");
  t.column("theta", "rad", "bin centre");
  t.column("collisions", "1", "collisions with theta in the bin");
  t.column_with_error("P_theta", "1/rad", "impact-angle density P(theta) (Poisson error)");
  t.column("beta_samples", "1", "collisions with beta defined (complete, xi_t != 0)");
  t.column_with_error("beta_mean", "1", "mean roughness beta(theta) in the bin");
  t.column("beta_std", "1", "Delta beta(theta): standard deviation of beta in the bin");
  t.column("beta_walton_braun", "1",
           "Walton-Braun beta(theta) at the bin centre, e = 1, beta0 = 0");
  t.column("P_no_spin", "1/rad", "cos(theta): random collisions without spin");
  t.column("P_spin_model", "1/rad", "spin model P(theta), sigma = " + short_text(spin_ratio));
  std::vector<double> mus;
  for (const SeriesAnalysis& a : study.analyses) {
    if (!a.angles) continue;
    if (std::none_of(mus.begin(), mus.end(), [&](double m) { return m == a.mu; }))
      mus.push_back(a.mu);
    const WaltonBraunModel wb{a.mu, 1.0, 0.0, 0.5};
    for (const ImpactAngleBin& bin : a.angles->bins) {
      key_cells(t.row(), a.nu_requested, a.nu, a.mu)
          .set("theta_lower", bin.theta_lower)
          .set("theta_upper", bin.theta_upper)
          .set("theta", bin.theta)
          .set("collisions", static_cast<std::int64_t>(bin.collisions))
          .set("P_theta", Estimate{bin.density, bin.density_error})
          .set("beta_samples", static_cast<std::int64_t>(bin.roughness_samples))
          .set("beta_mean", Estimate{bin.roughness_mean, bin.roughness_mean_error})
          .set("beta_std", bin.roughness_std)
          .set("beta_walton_braun", walton_braun_roughness(bin.theta, wb))
          .set("P_no_spin", impact_angle_density_without_spin(bin.theta))
          .set("P_spin_model", spin_model_impact_angle_density(bin.theta, spin_ratio));
    }
    add_run_ids(t, a.collision_run_ids);
    if (a.angles->undefined_angle > 0)
      t.notes.push_back("nu = " + short_text(a.nu_requested) + ", mu = " + short_text(a.mu) + ": " +
                        std::to_string(a.angles->undefined_angle) +
                        " collision(s) with xi_n <= 0 have no theta and are left out");
  }
  if (t.rows().empty()) {
    f.skipped = "figure 4 needs runs with recorded collisions at any (nu, mu); found none";
    return f;
  }
  t.notes.push_back(
      "reference curves: Walton-Braun with e = 1, beta0 = 0, K = 1/2; P = cos(theta); "
      "spin model with sigma = " +
      short_text(spin_ratio) +
      " in the corrected form of docs/engine.md (cos^2 theta, b uniform in [-2a, 2a])");
  f.tables.push_back(std::move(t));

  Table ref("figure4_reference", "reference curves of figure 4 on a fine theta grid");
  ref.column("mu", "1", "friction coefficient of the Walton-Braun curve");
  ref.column("theta", "rad", "impact angle");
  ref.column("beta_walton_braun", "1",
             "-1 + (1 + 1/K) mu (1 + e) cot(theta) above theta0, beta0 below");
  ref.column("P_no_spin", "1/rad", "cos(theta)");
  ref.column("P_spin_model", "1/rad", "spin model P(theta), sigma = " + short_text(spin_ratio));
  const std::size_t n = std::max<std::size_t>(study.options.reference_points, 2);
  for (double mu : mus) {
    const WaltonBraunModel wb{mu, 1.0, 0.0, 0.5};
    const double theta0 = walton_braun_sticking_angle(wb);
    std::vector<double> grid;
    for (std::size_t k = 0; k < n; ++k)
      grid.push_back(0.5 * std::numbers::pi * (static_cast<double>(k) + 0.5) /
                     static_cast<double>(n));
    grid.push_back(theta0);  // the kink of Walton-Braun's curve
    std::sort(grid.begin(), grid.end());
    for (double theta : grid) {
      if (!(theta > 0.0 && theta < 0.5 * std::numbers::pi)) continue;
      ref.row()
          .set("mu", mu)
          .set("theta", theta)
          .set("beta_walton_braun", walton_braun_roughness(theta, wb))
          .set("P_no_spin", impact_angle_density_without_spin(theta))
          .set("P_spin_model", spin_model_impact_angle_density(theta, spin_ratio));
    }
  }
  ref.run_ids = f.tables.front().run_ids;
  f.tables.push_back(std::move(ref));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Figure 5: β̄ and β_eff

Figure figure5(const Study& study) {
  Figure f;
  f.number = 5;
  f.title = "beta_bar and beta_eff +- Delta beta per (nu, mu)";
  Table t("figure5", f.title);
  key_columns(t, "realised area fraction (mean over the series)");
  t.column("points", "1", "parameter points of the series (replicas averaged)");
  t.column("collisions", "1", "collisions pooled for beta_bar");
  t.column_with_error("beta_bar", "1", "integral of beta(theta) P(theta) dtheta");
  t.column("beta_eff", "1", "argmin over [-1, 1] of C(beta) (physics.md §9)");
  t.column("delta_beta", "1", "sqrt(C_min / alpha): C(beta_eff +- delta_beta) = 2 C_min");
  t.column("C_min", "1", "C(beta_eff)");
  t.column("sigma_plus_terms", "1", "sheared points in the sigma_+ term of C");
  t.column("sigma_minus_terms", "1", "sheared points with torque in the sigma_- term of C");
  t.column("beta_eff_status", "-", "interior, lower_bound, upper_bound or no_curvature");
  for (const SeriesAnalysis& a : study.analyses) {
    if (!a.angles && !a.roughness) continue;
    key_cells(t.row(), a.nu_requested, a.nu, a.mu)
        .set("points", count_cell(a.points.size()));
    if (a.angles) {
      t.set("collisions", static_cast<std::int64_t>(a.angles->collisions))
          .set("beta_bar", Estimate{a.angles->mean_roughness, a.angles->mean_roughness_error});
      add_run_ids(t, a.collision_run_ids);
    }
    if (a.roughness) {
      const EffectiveRoughness& e = *a.roughness;
      const char* status =
          e.status == EffectiveRoughnessStatus::interior_minimum         ? "interior"
          : e.status == EffectiveRoughnessStatus::minimum_at_lower_bound ? "lower_bound"
          : e.status == EffectiveRoughnessStatus::minimum_at_upper_bound ? "upper_bound"
                                                                         : "no_curvature";
      t.set("beta_eff", e.beta_eff)
          .set("delta_beta", e.delta_beta)
          .set("C_min", e.C_min)
          .set("sigma_plus_terms", count_cell(e.runs_used))
          .set("sigma_minus_terms", count_cell(e.sigma_minus_terms))
          .set("beta_eff_status", std::string(status));
      for (const RunPoint* p : a.sheared) add_run_ids(t, *p);
      if (!e.message.empty())
        t.notes.push_back("nu = " + short_text(a.nu_requested) + ", mu = " + short_text(a.mu) +
                          ": beta_eff: " + e.message);
    } else {
      t.notes.push_back("nu = " + short_text(a.nu_requested) + ", mu = " + short_text(a.mu) +
                        ": no beta_eff: " + a.roughness_note);
    }
  }
  if (t.rows().empty()) {
    f.skipped =
        "figure 5 needs, at some (nu, mu), runs with recorded collisions (beta_bar) or sheared "
        "runs with g(r) recorded (beta_eff); found none";
    return f;
  }
  f.tables.push_back(std::move(t));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Figure 6: stresses against Lun's theory

Figure figure6(const Study& study) {
  Figure f;
  f.number = 6;
  f.title =
      "sigma~_+^(c), sigma~_+^(k) and -sigma~_- vs -r: simulation and Lun's theory with beta_bar "
      "and beta_eff";
  const auto found = sheared_targets(study, {{0.1, 0.3}, {0.1, 0.8}, {0.7, 0.3}, {0.7, 0.8}}, f);
  if (found.empty()) {
    f.skipped =
        "figure 6 needs sheared runs at nu in {0.1, 0.7} and mu in {0.3, 0.8} (with collisions "
        "for beta_bar and g(r) for the theory); found none";
    f.notes.clear();
    return f;
  }
  Table t("figure6", f.title);
  point_columns(t);
  t.column_with_error("minus_r", "1", "-r = -R / gamma_dot");
  t.column_with_error("sigma_plus_contact_tilde", "1", "contact part of sigma_+ / (m gamma_dot^2)");
  t.column_with_error("sigma_plus_kinetic_tilde", "1", "kinetic part of sigma_+ / (m gamma_dot^2)");
  t.column_with_error("minus_sigma_minus_tilde", "1", "-sigma_- / (m gamma_dot^2)");
  t.column("beta_bar", "1", "roughness of the first theory: beta_bar of the (nu, mu) series");
  t.column("lun_sigma_plus_contact_beta_bar", "1",
           "Lun: X_c gamma_dot / 2 / (m gamma_dot^2) at beta_bar");
  t.column("lun_sigma_plus_kinetic_beta_bar", "1",
           "Lun: mu_k gamma_dot / (m gamma_dot^2) at beta_bar");
  t.column("lun_minus_sigma_minus_beta_bar", "1",
           "Lun: -sigma_- / (m gamma_dot^2) at the measured R, beta_bar");
  t.column("beta_eff", "1", "roughness of the second theory: beta_eff of the series");
  t.column("lun_sigma_plus_contact_beta_eff", "1", "Lun's sigma~_+^(c) at beta_eff");
  t.column("lun_sigma_plus_kinetic_beta_eff", "1", "Lun's sigma~_+^(k) at beta_eff");
  t.column("lun_minus_sigma_minus_beta_eff", "1", "Lun's -sigma~_- at beta_eff");
  for (const SeriesAnalysis* a : found) {
    const double beta_bar = a->angles ? a->angles->mean_roughness : kNaN;
    const double beta_eff = a->roughness ? a->roughness->beta_eff : kNaN;
    if (!a->angles)
      t.notes.push_back("nu = " + short_text(a->nu_requested) + ", mu = " + short_text(a->mu) +
                        ": no collisions recorded, so no beta_bar and no theory with it");
    if (!a->roughness)
      t.notes.push_back("nu = " + short_text(a->nu_requested) + ", mu = " + short_text(a->mu) +
                        ": no beta_eff (" + a->roughness_note + ")");
    for (const RunPoint* p : a->sheared) {
      t.row();
      point_cells(t, *p);
      t.set("minus_r", negated(p->bagnold("R")))
          .set("sigma_plus_contact_tilde", p->bagnold("sigma_plus_contact"))
          .set("sigma_plus_kinetic_tilde", p->bagnold("sigma_plus_kinetic"))
          .set("minus_sigma_minus_tilde", negated(p->bagnold("sigma_minus")))
          .set("beta_bar", beta_bar)
          .set("beta_eff", beta_eff);
      if (std::isfinite(beta_bar))
        if (const auto s = lun_or_note(*p, beta_bar, "beta_bar", t.notes))
          t.set("lun_sigma_plus_contact_beta_bar", s->sigma_plus_collisional)
              .set("lun_sigma_plus_kinetic_beta_bar", s->sigma_plus_kinetic)
              .set("lun_minus_sigma_minus_beta_bar", -s->sigma_minus);
      if (std::isfinite(beta_eff))
        if (const auto s = lun_or_note(*p, beta_eff, "beta_eff", t.notes))
          t.set("lun_sigma_plus_contact_beta_eff", s->sigma_plus_collisional)
              .set("lun_sigma_plus_kinetic_beta_eff", s->sigma_plus_kinetic)
              .set("lun_minus_sigma_minus_beta_eff", -s->sigma_minus);
      add_run_ids(t, *p);
    }
  }
  t.notes.insert(t.notes.begin(), f.notes.begin(), f.notes.end());
  t.notes.push_back(
      "theory per point with that point's measured T_t, T_r, g0, nu, R and rho = nu/pi, "
      "e = 1, K = 1/2, d = 2 (physics.md §9; sigma_+^(c) = X_c gamma_dot / 2, "
      "docs/engine.md)");
  f.tables.push_back(std::move(t));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Figure 7: Φ̃ with its fit and Kanatani's Φ_K

Figure figure7(const Study& study) {
  Figure f;
  f.number = 7;
  f.title = "Phi~ vs -r at nu = 0.8: simulation, fit A + B r^2 and Kanatani's Phi_K";
  const auto found = sheared_targets(study, {{0.8, 0.3}, {0.8, 0.8}}, f);
  if (found.empty()) {
    f.skipped =
        "figure 7 needs sheared runs at nu = 0.8 and mu in {0.3, 0.8} (a torque sweep); found none";
    f.notes.clear();
    return f;
  }
  Table t("figure7", f.title);
  point_columns(t);
  t.column_with_error("minus_r", "1", "-r = -R / gamma_dot");
  t.column_with_error("Phi_tilde", "1", "dissipation function Phi / (m gamma_dot^3)");
  t.column_with_error("D_tilde", "1",
                      "friction power D / (m gamma_dot^3) (equals Phi~ in a steady state)");
  t.column_with_error("Phi_fit", "1",
                      "A + B r^2 at the point's r (error from the fit's covariance)");
  t.column_with_error("p_contact_tilde", "1", "measured contact pressure p_c / (m gamma_dot^2)");
  t.column_with_error("Phi_K_tilde", "1", "Kanatani: sqrt(2d) mu p~_c sqrt(1/8 + r^2)");
  t.notes = f.notes;
  for (const SeriesAnalysis* a : found) {
    if (a->dissipation) {
      const auto& d = *a->dissipation;
      t.notes.push_back(
          "mu = " + short_text(a->mu) + ": Phi~ = A + B r^2 with A = " + short_text(d.A) + " +- " +
          short_text(d.A_error) + ", B = " + short_text(d.B) + " +- " + short_text(d.B_error) +
          ", chi2/dof = " + short_text(d.fit.reduced_chi_squared()));
    } else {
      t.notes.push_back("mu = " + short_text(a->mu) + ": no fit of Phi~: " + a->fit_note);
    }
    for (const RunPoint* p : a->sheared) {
      const Estimate r = p->bagnold("R"), pc = p->bagnold("pressure_contact");
      t.row();
      point_cells(t, *p);
      t.set("minus_r", negated(r))
          .set("Phi_tilde", p->bagnold("Phi"))
          .set("D_tilde", p->bagnold("dissipation"))
          .set("p_contact_tilde", pc);
      if (a->dissipation && r.available()) {
        const auto& d = *a->dissipation;
        const double r2 = r.mean * r.mean;
        t.set("Phi_fit", Estimate{d.A + d.B * r2, combination_error(d.fit, {1.0, r2})});
      }
      if (r.available() && pc.available()) {
        // §10 in Bagnold units: Φ_K / (m γ̇³) = √(2d) μ (p_c / m γ̇²)(ω̂ / γ̇), ω̂/γ̇ = (1/8 + r²)^½.
        const double w = omega_hat(1.0, r.mean);
        const double phi_k = kanatani_dissipation(2, p->mu, pc.mean, w);
        const double c = std::sqrt(4.0) * p->mu;
        const double error = c * std::hypot(w * pc.error, pc.mean * r.mean / w * r.error);
        t.set("Phi_K_tilde", Estimate{phi_k, error});
      }
      add_run_ids(t, *p);
    }
  }
  f.tables.push_back(std::move(t));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Figure 8: direct fits against Kanatani's decomposition

Figure figure8(const Study& study) {
  Figure f;
  f.number = 8;
  f.title =
      "sigma~_+ and -sigma~_- vs -r at nu = 0.8: simulation, direct fits, Kanatani's decomposition";
  const auto found = sheared_targets(study, {{0.8, 0.3}, {0.8, 0.8}}, f);
  if (found.empty()) {
    f.skipped =
        "figure 8 needs sheared runs at nu = 0.8 and mu in {0.3, 0.8} (a torque sweep); found none";
    f.notes.clear();
    return f;
  }
  Table t("figure8", f.title);
  point_columns(t);
  t.column_with_error("minus_r", "1", "-r = -R / gamma_dot");
  t.column_with_error("sigma_plus_tilde", "1", "sigma_+ / (m gamma_dot^2)");
  t.column_with_error("minus_sigma_minus_tilde", "1", "-sigma_- / (m gamma_dot^2)");
  t.column_with_error("fit_sigma_plus", "1", "direct fit A_+ + B_+ r^2");
  t.column_with_error("fit_minus_sigma_minus", "1", "direct fit -A_- r");
  t.column_with_error("kanatani_sigma_plus", "1", "Kanatani A + (B/3) r^2 from the Phi~ fit");
  t.column_with_error("kanatani_minus_sigma_minus", "1", "Kanatani -(B/3) r from the Phi~ fit");
  t.notes = f.notes;

  Table c("figure8_coefficients",
          "coefficients of figure 8: direct fits and Kanatani's prediction from Phi~ = A + B r^2");
  key_columns(c, "realised area fraction (mean over the series)");
  c.column("points", "1", "sheared points fitted");
  c.column_with_error("A", "1", "Phi~ = A + B r^2");
  c.column_with_error("B", "1", "Phi~ = A + B r^2");
  c.column("Phi_chi2_dof", "1", "chi^2 per degree of freedom of the Phi~ fit");
  c.column_with_error("A_plus", "1", "direct fit sigma~_+ = A_+ + B_+ r^2");
  c.column_with_error("B_plus", "1", "direct fit sigma~_+ = A_+ + B_+ r^2");
  c.column("sigma_plus_chi2_dof", "1", "chi^2 per degree of freedom of the sigma~_+ fit");
  c.column_with_error("A_minus", "1", "direct fit sigma~_- = A_- r");
  c.column("sigma_minus_chi2_dof", "1", "chi^2 per degree of freedom of the sigma~_- fit");
  c.column_with_error("kanatani_A_plus", "1", "Kanatani's A_+ = A");
  c.column_with_error("kanatani_B_plus", "1", "Kanatani's B_+ = B/3");
  c.column_with_error("kanatani_A_minus", "1", "Kanatani's A_- = B/3");

  for (const SeriesAnalysis* a : found) {
    if (!a->fit_note.empty()) t.notes.push_back("mu = " + short_text(a->mu) + ": " + a->fit_note);
    for (const RunPoint* p : a->sheared) {
      const Estimate r = p->bagnold("R");
      t.row();
      point_cells(t, *p);
      t.set("minus_r", negated(r))
          .set("sigma_plus_tilde", p->bagnold("sigma_plus"))
          .set("minus_sigma_minus_tilde", negated(p->bagnold("sigma_minus")));
      if (r.available()) {
        const double x = r.mean, x2 = x * x;
        if (a->sigma_plus)
          t.set("fit_sigma_plus", Estimate{a->sigma_plus->A + a->sigma_plus->B * x2,
                                           combination_error(a->sigma_plus->fit, {1.0, x2})});
        if (a->sigma_minus)
          t.set("fit_minus_sigma_minus",
                Estimate{-a->sigma_minus->slope * x, std::abs(x) * a->sigma_minus->slope_error});
        if (a->dissipation) {
          const auto k = kanatani_decomposition(a->dissipation->A, a->dissipation->B, x);
          t.set("kanatani_sigma_plus",
                Estimate{k.sigma_plus, combination_error(a->dissipation->fit, {1.0, x2 / 3.0})})
              .set(
                  "kanatani_minus_sigma_minus",
                  Estimate{-k.sigma_minus, combination_error(a->dissipation->fit, {0.0, x / 3.0})});
        }
      }
      add_run_ids(t, *p);
    }
    key_cells(c.row(), a->nu_requested, a->nu, a->mu)
        .set("points", count_cell(a->sheared.size()));
    if (a->dissipation) {
      c.set("A", Estimate{a->dissipation->A, a->dissipation->A_error})
          .set("B", Estimate{a->dissipation->B, a->dissipation->B_error})
          .set("Phi_chi2_dof", a->dissipation->fit.reduced_chi_squared());
    }
    if (a->sigma_plus) {
      c.set("A_plus", Estimate{a->sigma_plus->A, a->sigma_plus->A_error})
          .set("B_plus", Estimate{a->sigma_plus->B, a->sigma_plus->B_error})
          .set("sigma_plus_chi2_dof", a->sigma_plus->fit.reduced_chi_squared());
    }
    if (a->sigma_minus) {
      c.set("A_minus", Estimate{a->sigma_minus->slope, a->sigma_minus->slope_error})
          .set("sigma_minus_chi2_dof", a->sigma_minus->fit.reduced_chi_squared());
    }
    if (a->kanatani) {
      c.set("kanatani_A_plus", Estimate{a->kanatani->A_plus, a->kanatani->A_plus_error})
          .set("kanatani_B_plus", Estimate{a->kanatani->B_plus, a->kanatani->B_plus_error})
          .set("kanatani_A_minus", Estimate{a->kanatani->A_minus, a->kanatani->A_minus_error});
    }
    for (const RunPoint* p : a->sheared) add_run_ids(c, *p);
  }
  c.notes = t.notes;
  f.tables.push_back(std::move(t));
  f.tables.push_back(std::move(c));
  return f;
}

std::vector<Figure> build_figures(const Study& study) {
  return {figure1(study), figure2(study), figure3(study), figure4(study),
          figure5(study), figure6(study), figure7(study), figure8(study)};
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
  out << "# columns: name [unit]; *_err is the standard error of the column before it; empty = "
         "not available (docs/analysis.md)\n";
  for (std::size_t i = 0; i < table.columns().size(); ++i)
    out << (i ? "," : "") << table.columns()[i].header();
  out << "\n";
  for (const auto& row : table.rows()) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out << ",";
      const Cell& cell = row[i];
      if (const double* x = std::get_if<double>(&cell)) {
        out << number_text(*x);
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
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out)
    throw std::runtime_error("cannot write " + path.string() +
                             ": check that the folder is writable");
  out << csv_text(table, sources);
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string() + " (disk full?)");
  return path;
}

}  // namespace spinshear::analysis
