#include "spinshear/analysis/series_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace spinshear::analysis {

namespace {

void append(std::string& note, const std::string& text) {
  if (!note.empty()) note += "; ";
  note += text;
}

}  // namespace

std::vector<std::string> SeriesAnalysis::run_ids() const {
  std::vector<std::string> ids;
  for (const RunPoint* p : points)
    for (auto& id : p->run_ids()) ids.push_back(std::move(id));
  return ids;
}

double SeriesAnalysis::r_min() const {
  double r = std::numeric_limits<double>::quiet_NaN();
  for (const RunPoint* p : sheared) {
    const double x = p->bagnold("R").mean;
    if (std::isfinite(x) && !(x >= r)) r = x;
  }
  return r;
}

double SeriesAnalysis::r_max() const {
  double r = std::numeric_limits<double>::quiet_NaN();
  for (const RunPoint* p : sheared) {
    const double x = p->bagnold("R").mean;
    if (std::isfinite(x) && !(x <= r)) r = x;
  }
  return r;
}

std::vector<MeasuredPoint> bagnold_points(const std::vector<const RunPoint*>& points,
                                          std::string_view observable) {
  std::vector<MeasuredPoint> measured;
  for (const RunPoint* p : points) {
    const Estimate r = p->bagnold("R"), value = p->bagnold(observable);
    if (!r.available() || !value.available()) continue;
    measured.push_back({r.mean, value.mean, value.error});
  }
  return measured;
}

std::vector<ShearRunStresses> roughness_inputs(const std::vector<const RunPoint*>& points,
                                               std::size_t* left_out,
                                               std::vector<ShearRunErrors>* errors) {
  std::vector<ShearRunStresses> runs;
  std::size_t skipped = 0;
  for (const RunPoint* p : points) {
    const auto inputs = lun_inputs(*p, 0.0);
    const Estimate R = p->raw("R"), sp = p->raw("sigma_plus"), sm = p->raw("sigma_minus");
    if (!p->sheared() || !inputs || !R.available() || !sp.available() || !sm.available()) {
      ++skipped;
      continue;
    }
    ShearRunStresses run;
    run.theory_inputs = *inputs;
    run.gamma_dot = p->gamma_dot;
    // §9 leaves the runs with R = 0 out of the σ_− term: those are the runs without torque,
    // whose measured R and σ_− are zero within their error bars (relative misfits of pure
    // noise would otherwise dominate C).
    run.mismatch = p->torqued() ? R.mean : 0.0;
    run.sigma_plus_measured = sp.mean;
    run.sigma_minus_measured = sm.mean;
    runs.push_back(run);
    if (errors)
      errors->push_back({p->raw("T_t").error, p->raw("T_r").error, p->raw("g0").error, R.error,
                         sp.error, sm.error});
  }
  if (left_out) *left_out = skipped;
  return runs;
}

SeriesAnalysis analyse_series(const Series& series) {
  SeriesAnalysis a;
  a.nu_requested = series.nu_requested;
  a.mu = series.mu;
  a.restitution = series.restitution;
  a.state = series.state;
  a.monodisperse = series.monodisperse;
  a.points = series.points;
  double nu = 0.0;
  for (const RunPoint* p : series.points) {
    nu += p->nu;
    if (p->sheared()) a.sheared.push_back(p);
  }
  a.nu = series.points.empty() ? std::numeric_limits<double>::quiet_NaN()
                               : nu / static_cast<double>(series.points.size());

  // §8: every collision of every run of (ν, μ) counts once.
  std::vector<const RunCollisions*> collisions;
  for (const RunPoint* p : series.points)
    for (const RunRecord* r : p->runs)
      if (r->collisions) {
        collisions.push_back(&*r->collisions);
        a.collision_run_ids.push_back(r->run_id);
      }
  if (!collisions.empty()) a.angles = impact_angle_statistics(collisions);

  // §9: β_eff ± Δβ.
  std::size_t left_out = 0;
  std::vector<ShearRunErrors> errors;
  const std::vector<ShearRunStresses> runs = roughness_inputs(a.sheared, &left_out, &errors);
  if (!a.monodisperse) {
    a.roughness_note =
        "not applicable: Lun's theory, of which beta_eff is a fit, is for disks of one size";
  } else if (runs.empty()) {
    a.roughness_note = a.sheared.empty()
                           ? "no sheared run"
                           : "no sheared run with T_t, T_r, g0 and stresses (g0 needs g(r))";
  } else {
    try {
      a.roughness = fit_effective_roughness(runs);
      // Refits pinned on the bound spread by ~0: that would read as a precise value.
      if (a.roughness->at_bound())
        append(a.roughness->message, "no error for beta_eff: the fit is at its bound");
      else
        a.roughness->beta_eff_error = effective_roughness_uncertainty(runs, errors);
      if (left_out > 0)
        append(a.roughness->message,
               std::to_string(left_out) + " point(s) without g0 or stresses left out");
    } catch (const std::invalid_argument& error) {
      a.roughness_note = error.what();
    }
  }

  // §10: the fits in Bagnold units against r.
  const auto phi = bagnold_points(a.sheared, "Phi");
  const auto plus = bagnold_points(a.sheared, "sigma_plus");
  const auto minus = bagnold_points(a.sheared, "sigma_minus");
  auto attempt = [&](const char* what, auto fit) {
    try {
      fit();
    } catch (const std::invalid_argument& error) {
      append(a.fit_note, std::string(what) + ": " + error.what());
    }
  };
  if (phi.size() < 2) {
    append(a.fit_note,
           "Phi~ = A + B r^2 needs 2 sheared points, found " + std::to_string(phi.size()));
  } else {
    attempt("Phi~ fit", [&] {
      a.dissipation = fit_dissipation_vs_mismatch(phi);
      if (a.monodisperse)
        a.kanatani = kanatani_coefficients(*a.dissipation);
      else
        a.kanatani_note = "not applicable: Kanatani's theory is for disks of one size";
    });
  }
  if (plus.size() < 2) {
    append(a.fit_note,
           "sigma~_+ = A_+ + B_+ r^2 needs 2 sheared points, found " + std::to_string(plus.size()));
  } else {
    attempt("sigma~_+ fit", [&] { a.sigma_plus = fit_sigma_plus_vs_mismatch(plus); });
  }
  const bool any_torque = std::any_of(a.sheared.begin(), a.sheared.end(),
                                      [](const RunPoint* p) { return p->torqued(); });
  if (minus.empty() || !any_torque) {
    append(a.fit_note, "sigma~_- = A_- r needs a sheared point with torque (r != 0)");
  } else {
    attempt("sigma~_- fit", [&] { a.sigma_minus = fit_sigma_minus_vs_mismatch(minus); });
  }
  return a;
}

std::string state_value_text(const schema::ParameterValue& value) {
  if (const auto* x = std::get_if<double>(&value)) return schema::significant(*x, 6);
  if (const auto* n = std::get_if<std::uint64_t>(&value)) return std::to_string(*n);
  if (const auto* t = std::get_if<std::string>(&value)) return *t;
  return schema::to_text(value);
}

std::string series_name(const SeriesAnalysis& a, bool picture) {
  std::string text = std::string(picture ? "ν = " : "nu = ") +
                     schema::significant(a.nu_requested, 6) + (picture ? ", μ = " : ", mu = ") +
                     schema::significant(a.mu, 6);
  for (const auto& column : a.named) {
    const auto it = a.state.find(column);
    const schema::Parameter* p = nullptr;
    for (const schema::Parameter* q : schema::state_parameters())
      if (q->column == column) p = q;
    if (p == nullptr || it == a.state.end()) continue;
    // A parameter that does not apply to this series (κ_t/κ_n without the spring) is NaN: left
    // out, the law's name already says why.
    if (const auto* x = std::get_if<double>(&it->second); x && std::isnan(*x)) continue;
    std::string name = schema::symbol_of(*p);
    const bool ascii = std::all_of(name.begin(), name.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 0x80; });
    if (!picture && !ascii) name = p->name;
    // A name without a symbol is words: gnuplot's enhanced text would subscript after '_'.
    if (picture && name == p->name) std::replace(name.begin(), name.end(), '_', ' ');
    text += ", " + name + " = " + state_value_text(it->second);
  }
  return text;
}

}  // namespace spinshear::analysis
