#include "spinshear/planning/accuracy_model.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "spinshear/schema/numbers.hpp"

namespace spinshear::planning {

using namespace analysis;
using schema::significant;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double window_of(const RunRecord& r) {
  return static_cast<double>(r.measure_steps) * r.dt * r.gamma_dot;
}

const CostSeries* series_of(const CostState& state, Knob knob) {
  for (const CostSeries* s : state.series)
    if (s->knob == knob) return s;
  return nullptr;
}

double median(std::vector<double> x) {
  if (x.empty()) return kNaN;
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

// The amplitude c of d_i = c x_i by weighted least squares (weights 1/noise²), bounded above
// by one standard error of the fit: |ĉ| + σ_ĉ. Noisy points weigh little, and a bias hidden in
// the noise is bounded by it. The noise of a point without an error counts as 1 (100 %).
struct Amplitude {
  double bound = 0, chi2 = 0;
};
Amplitude fit_amplitude(const std::vector<std::pair<double, Estimate>>& points) {
  double sxx = 0, sxd = 0;
  for (const auto& [x, d] : points) {
    const double n = std::isfinite(d.error) && d.error > 0 ? d.error : 1.0;
    sxx += x * x / (n * n);
    sxd += x * d.mean / (n * n);
  }
  Amplitude a;
  if (!(sxx > 0)) return a;
  const double c = sxd / sxx;
  for (const auto& [x, d] : points) {
    const double n = std::isfinite(d.error) && d.error > 0 ? d.error : 1.0;
    a.chi2 += (d.mean - c * x) * (d.mean - c * x) / (n * n);
  }
  a.bound = std::abs(c) + 1.0 / std::sqrt(sxx);
  return a;
}

// a Δt^p through the Δt series, d_i = a (Δt_i^p − Δt_ref^p): p in [1, 3] the best fit when the
// largest Δt deviates significantly (beyond twice its noise), else 1 (the slowest decrease:
// conservative below the measured Δt).
void fit_time_step(const CostSeries& s, Quantity q, ErrorLaw& law) {
  const CostPoint& ref = s.points.back();
  auto points_for = [&](double p) {
    std::vector<std::pair<double, Estimate>> points;
    for (const CostPoint& c : s.points)
      if (!c.reference && c[q].deviation.available())
        points.emplace_back(std::pow(c.value, p) - std::pow(ref.value, p), c[q].deviation);
    return points;
  };
  law.dt_exponent = 1.0;
  const Estimate& largest = s.points.front()[q].deviation;
  if (!s.points.front().reference && largest.available() &&
      std::abs(largest.mean) > 2.0 * largest.error) {
    double best = fit_amplitude(points_for(1.0)).chi2;
    for (double p = 1.1; p <= 3.0 + 1e-9; p += 0.1) {
      const double chi2 = fit_amplitude(points_for(p)).chi2;
      if (chi2 < best) {
        best = chi2;
        law.dt_exponent = p;
      }
    }
  }
  law.dt_amplitude = fit_amplitude(points_for(law.dt_exponent)).bound;
}

// b / L through the box series, d_i = b (1/L_i − 1/L_ref).
void fit_box(const CostSeries& s, Quantity q, ErrorLaw& law) {
  const CostPoint& ref = s.points.back();
  std::vector<std::pair<double, Estimate>> points;
  for (const CostPoint& p : s.points)
    if (!p.reference && p[q].deviation.available())
      points.emplace_back(1.0 / p.value - 1.0 / ref.value, p[q].deviation);
  law.box_amplitude = fit_amplitude(points).bound;
}

// k: the statistical error of one run at W L² = 1, the larger of the runs' own block-average
// errors (median) and the replicas' spread (root mean square over the settings).
void fit_statistics(const CostState& state, Quantity q, ErrorLaw& law) {
  std::vector<double> from_blocks;
  double spread_sum = 0.0;
  std::size_t spread_n = 0;
  for (const CostSeries* s : state.series) {
    const double scale = std::abs(s->points.back()[q].value.mean);
    if (!(scale > 0)) continue;
    for (const CostPoint& p : s->points) {
      const double w = window_of(*p.run), L = p.run->box;
      const double root = std::sqrt(w) * L;
      for (const RunRecord* r : p.runs) {
        const Estimate e = measured(*r, q);
        if (e.available() && std::isfinite(e.error)) from_blocks.push_back(e.error / scale * root);
      }
      if (std::isfinite(p[q].spread)) {
        spread_sum += (p[q].spread * root) * (p[q].spread * root);
        ++spread_n;
      }
    }
  }
  const double blocks = median(from_blocks);
  const double spread = spread_n ? std::sqrt(spread_sum / static_cast<double>(spread_n)) : kNaN;
  law.statistics =
      std::max(std::isfinite(blocks) ? blocks : 0.0, std::isfinite(spread) ? spread : 0.0);
}

// The smallest value of the series (ascending in accuracy) whose every compared quantity is
// within twice its noise of the reference: no measured bias.
double unbiased_from(const CostSeries& s) {
  for (const CostPoint& p : s.points) {
    bool unbiased = true;
    for (Quantity q : kQuantities) {
      if (!s.compared[static_cast<std::size_t>(q)]) continue;
      const Estimate& d = p[q].deviation;
      if (d.available() && std::abs(d.mean) > 2.0 * (std::isfinite(d.error) ? d.error : 0.0))
        unbiased = false;
    }
    if (unbiased) return p.value;
  }
  return s.points.back().value;
}

}  // namespace

std::string ModelState::text() const {
  const std::string e = restitution == 1.0 ? "" : fmt::format(", e = {:.3g}", restitution);
  if (torque)
    return fmt::format("nu = {:.3g}, mu = {:.3g}{}, torque (tau_scaled = {:.4g})", nu, mu, e,
                       tau_scaled);
  return fmt::format("nu = {:.3g}, mu = {:.3g}{}, no torque", nu, mu, e);
}

AccuracyModel fit_accuracy_model(const CostReport& report, const std::string& source) {
  AccuracyModel model;
  model.source = source;
  for (const CostState& state : report.states()) {
    const CostSeries* dt = series_of(state, Knob::time_step);
    const CostSeries* box = series_of(state, Knob::box);
    const CostSeries* window = series_of(state, Knob::window);
    const RunRecord& example = *dt->points.back().run;  // at the baseline but for its Δt
    if (!dt || !box || !window || !(example.gamma_dot > 0)) continue;
    ModelState m;
    m.nu = example.nu_requested;
    m.mu = example.mu;
    m.restitution = example.restitution;
    m.gamma_dot = example.gamma_dot;
    m.tau_scaled = std::isfinite(example.tau_scaled) ? example.tau_scaled : 0.0;
    m.torque = example.tau != 0.0;
    const CostSeries* warmup = series_of(state, Knob::warmup);
    m.warmup_strain =
        warmup ? unbiased_from(*warmup)
               : static_cast<double>(example.warmup_steps) * example.dt * example.gamma_dot;
    m.window_floor = unbiased_from(*window);
    m.dt_min = dt->points.back().value;
    m.dt_max = dt->points.front().value;
    m.box_min = box->points.front().value;
    m.box_max = box->points.back().value;
    m.window_min = window->points.front().value;
    m.window_max = window->points.back().value;
    // The baseline runs belong to every knob series: each run counts once.
    std::set<const RunRecord*> state_runs;
    for (const CostSeries* s : state.series)
      for (const CostPoint& p : s->points) state_runs.insert(p.runs.begin(), p.runs.end());
    std::vector<double> rates;
    for (const RunRecord* r : state_runs)
      if (std::isfinite(r->cpu_seconds) && r->cpu_seconds > 0)
        rates.push_back(r->cpu_seconds /
                        (static_cast<double>(r->particles) * static_cast<double>(r->steps)));
    m.runs = state_runs.size();
    m.cpu_seconds_per_particle_step = median(rates);
    for (Quantity q : kQuantities) {
      const std::size_t iq = static_cast<std::size_t>(q);
      ErrorLaw& law = m.laws[iq];
      law.compared = dt->compared[iq] && box->compared[iq] && window->compared[iq];
      if (!law.compared) continue;
      fit_time_step(*dt, q, law);
      fit_box(*box, q, law);
      fit_statistics(state, q, law);
    }
    model.states.push_back(m);
  }
  if (model.states.empty())
    throw std::invalid_argument(
        "no sheared state has a dt, a box and a window series to fit error laws to: run "
        "campaigns/accuracy.toml");
  return model;
}

AccuracyModel update_accuracy_model(const AccuracyModel& old, const AccuracyModel& fitted) {
  auto same_state = [](const ModelState& a, const ModelState& b) {
    return std::abs(a.nu - b.nu) < 1e-9 && std::abs(a.mu - b.mu) < 1e-9 &&
           a.restitution == b.restitution && a.torque == b.torque;
  };
  AccuracyModel model;
  for (const ModelState& s : old.states) {
    if (std::any_of(fitted.states.begin(), fitted.states.end(),
                    [&](const ModelState& f) { return same_state(s, f); }))
      continue;
    ModelState kept = s;
    if (kept.source.empty()) kept.source = old.source;
    // The same (ν, μ) measured again with the other torque: its warm-up, window floor,
    // statistics and biases (more replicas, longer warm-ups, paired seeds) bound this state's
    // too, where they are larger. The biases too: the torque sweep at ν = 0.8, μ = 0.3, planned
    // at Δt = 0.015 by its own two-replica Δt law, came out 3 % low on σ̃_+ against
    // full-fidelity runs (docs/accuracy.md).
    for (const ModelState& f : fitted.states) {
      if (std::abs(f.nu - s.nu) > 1e-9 || std::abs(f.mu - s.mu) > 1e-9 ||
          f.restitution != s.restitution)
        continue;
      bool raised = false;
      auto raise = [&](double& mine, double theirs) {
        if (theirs > mine) {
          mine = theirs;
          raised = true;
        }
      };
      raise(kept.warmup_strain, f.warmup_strain);
      raise(kept.window_floor, f.window_floor);
      kept.window_max = std::max(kept.window_max, kept.window_floor);
      for (Quantity q : kQuantities) {
        if (!kept[q].compared || !f[q].compared) continue;
        ErrorLaw& law = kept.laws[static_cast<std::size_t>(q)];
        raise(law.statistics, f[q].statistics);
        raise(law.box_amplitude, f[q].box_amplitude);
        // Laws of different exponents compare by the bias each gives at this state's
        // largest measured Δt, the largest the planner may choose.
        auto dt_bias = [&](const ErrorLaw& l) {
          return l.dt_amplitude *
                 (std::pow(kept.dt_max, l.dt_exponent) - std::pow(kept.dt_min, l.dt_exponent));
        };
        if (dt_bias(f[q]) > dt_bias(law)) {
          law.dt_amplitude = f[q].dt_amplitude;
          law.dt_exponent = f[q].dt_exponent;
          raised = true;
        }
      }
      const std::string by = " (raised to " + (f.source.empty() ? fitted.source : f.source) + ")";
      if (raised && kept.source.find(by) == std::string::npos) kept.source += by;
    }
    model.states.push_back(kept);
  }
  for (const ModelState& s : fitted.states) {
    model.states.push_back(s);
    if (model.states.back().source.empty()) model.states.back().source = fitted.source;
  }
  std::stable_sort(model.states.begin(), model.states.end(),
                   [](const ModelState& a, const ModelState& b) {
                     return std::tie(a.nu, a.mu, a.restitution, a.torque) <
                            std::tie(b.nu, b.mu, b.restitution, b.torque);
                   });
  std::vector<std::string> sources;
  for (const ModelState& s : model.states)
    if (std::find(sources.begin(), sources.end(), s.source) == sources.end())
      sources.push_back(s.source);
  for (const std::string& source : sources)
    model.source += (model.source.empty() ? "" : "; ") + source;
  return model;
}

double predicted_error(const ModelState& state, Quantity quantity, double dt, double box,
                       double window, double replicas, double standard_errors) {
  const ErrorLaw& law = state[quantity];
  if (!law.compared) return kNaN;
  return law.dt_amplitude * std::max(0.0, std::pow(dt, law.dt_exponent) -
                                              std::pow(state.dt_min, law.dt_exponent)) +
         law.box_amplitude * std::max(0.0, 1.0 / box - 1.0 / state.box_max) +
         standard_errors * law.statistics / (std::sqrt(window * replicas) * box);
}

std::string accuracy_model_toml(const AccuracyModel& model) {
  std::ostringstream out;
  out << "# The accuracy model of spinshear plan --tolerance (docs/accuracy.md), fitted by\n"
         "#   spinshear report cost <accuracy campaign>/campaign.sqlite --write-model FILE\n"
         "# from "
      << model.source
      << ". Do not edit: regenerate it.\n"
         "# Relative error of one run of time step dt, box L [a] and window W [strain], averaged\n"
         "# over R replicas, per quantity, relative to the state's reference (the smallest dt, "
         "the\n"
         "# largest box):   dt_amplitude * (dt^dt_exponent - dt_ref^dt_exponent)\n"
         "#              + box_amplitude * (1/L - 1/L_ref) + statistics / (sqrt(W R) L)\n"
         "# (upper bounds: weighted least-squares fit + one standard error). A quantity that is\n"
         "# zero at a state (sigma_minus without torque) has no law there.\n\n"
         "[model]\nsource = \""
      << model.source << "\"\nstates = " << model.states.size() << "\n";
  for (const ModelState& s : model.states) {
    out << "\n[[state]]  # " << s.text() << "\n"
        << "nu = " << significant(s.nu, 6) << "\nmu = " << significant(s.mu, 6)
        << (s.restitution == 1.0 ? std::string()
                                 : "\nrestitution = " + significant(s.restitution, 6))
        << "\ngamma_dot = " << significant(s.gamma_dot, 6)
        << "\ntau_scaled = " << significant(s.tau_scaled, 6)
        << "\ntorque = " << (s.torque ? "true" : "false")
        << "\nwarmup_strain = " << significant(s.warmup_strain, 6) << "\ndt = ["
        << significant(s.dt_min, 6) << ", " << significant(s.dt_max, 6) << "]\nbox = ["
        << significant(s.box_min, 6) << ", " << significant(s.box_max, 6) << "]\nwindow = ["
        << significant(s.window_min, 6) << ", " << significant(s.window_max, 6)
        << "]\nwindow_floor = " << significant(s.window_floor, 6)
        << "\ncpu_seconds_per_particle_step = "
        << significant(std::isfinite(s.cpu_seconds_per_particle_step)
                           ? s.cpu_seconds_per_particle_step
                           : 0.0,
                       6)
        << "\nruns = " << s.runs << "\n";
    if (!s.source.empty()) out << "source = \"" << s.source << "\"\n";
    for (Quantity q : kQuantities) {
      const ErrorLaw& law = s[q];
      if (!law.compared) continue;
      out << "law." << name(q) << " = { dt_amplitude = " << significant(law.dt_amplitude, 6)
          << ", dt_exponent = " << significant(law.dt_exponent, 6)
          << ", box_amplitude = " << significant(law.box_amplitude, 6)
          << ", statistics = " << significant(law.statistics, 6) << " }\n";
    }
  }
  return out.str();
}

AccuracyModel read_accuracy_model(const std::filesystem::path& file) {
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << file.string() << ":" << e.source().begin.line << ": " << e.description();
    throw std::runtime_error(where.str());
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  auto fail = [&](const std::string& key, const std::string& why) {
    return std::runtime_error(file.string() + ": " + key + ": " + why +
                              " (regenerate the file with spinshear report cost --write-model)");
  };
  AccuracyModel model;
  model.source = root["model"]["source"].value_or(std::string());
  const toml::array* states = root["state"].as_array();
  if (!states || states->empty()) throw fail("state", "no [[state]] table");
  std::size_t index = 0;
  for (const toml::node& node : *states) {
    ++index;
    const std::string at = "state[" + std::to_string(index) + "]";
    const toml::table* t = node.as_table();
    if (!t) throw fail(at, "is not a table");
    auto number = [&](const char* key, double low, double high) {
      const std::optional<double> v = (*t)[key].value<double>();
      if (!v) throw fail(at + "." + key, "missing or not a number");
      if (!(*v >= low && *v <= high))
        throw fail(at + "." + key, significant(*v, 6) + " is outside [" + significant(low, 6) +
                                       ", " + significant(high, 6) + "]");
      return *v;
    };
    auto range = [&](const char* key, double& lo, double& hi) {
      const toml::array* a = (*t)[key].as_array();
      if (!a || a->size() != 2 || !(*a)[0].value<double>() || !(*a)[1].value<double>())
        throw fail(at + "." + key, "must be [low, high]");
      lo = *(*a)[0].value<double>();
      hi = *(*a)[1].value<double>();
      if (!(lo > 0 && hi >= lo)) throw fail(at + "." + key, "needs 0 < low <= high");
    };
    ModelState s;
    s.nu = number("nu", 0.0, 1.0);
    s.mu = number("mu", 0.0, 1e3);
    s.restitution = (*t)["restitution"] ? number("restitution", 0.0, 1.0) : 1.0;
    s.gamma_dot = number("gamma_dot", 1e-300, 1e3);
    s.tau_scaled = number("tau_scaled", -1e12, 1e12);
    const std::optional<bool> torque = (*t)["torque"].value<bool>();
    if (!torque) throw fail(at + ".torque", "missing or not true/false");
    s.torque = *torque;
    s.warmup_strain = number("warmup_strain", 0.0, 1e9);
    range("dt", s.dt_min, s.dt_max);
    range("box", s.box_min, s.box_max);
    range("window", s.window_min, s.window_max);
    s.window_floor = number("window_floor", s.window_min, s.window_max);
    s.cpu_seconds_per_particle_step = number("cpu_seconds_per_particle_step", 0.0, 1.0);
    s.runs = static_cast<std::size_t>(number("runs", 0.0, 1e12));
    s.source = (*t)["source"].value_or(std::string());
    const toml::table* laws = (*t)["law"].as_table();
    if (!laws) throw fail(at + ".law", "missing");
    for (const auto& [key, value] : *laws) {
      const auto it = std::find_if(kQuantities.begin(), kQuantities.end(),
                                   [&](Quantity q) { return key.str() == name(q); });
      if (it == kQuantities.end())
        throw fail(at + ".law." + std::string(key.str()),
                   "unknown quantity (sigma_plus, sigma_minus, p, Phi, T, g0, beta_eff)");
      const toml::table* l = value.as_table();
      const std::string lat = at + ".law." + std::string(key.str());
      if (!l) throw fail(lat, "is not a table");
      auto law_number = [&](const char* k, double low, double high) {
        const std::optional<double> v = (*l)[k].value<double>();
        if (!v || !(*v >= low && *v <= high))
          throw fail(lat + "." + k, "missing or outside [" + significant(low, 6) + ", " +
                                        significant(high, 6) + "]");
        return *v;
      };
      ErrorLaw& law = s.laws[static_cast<std::size_t>(*it)];
      law.compared = true;
      law.dt_amplitude = law_number("dt_amplitude", 0.0, 1e12);
      law.dt_exponent = law_number("dt_exponent", 0.1, 10.0);
      law.box_amplitude = law_number("box_amplitude", 0.0, 1e12);
      law.statistics = law_number("statistics", 0.0, 1e12);
    }
    model.states.push_back(s);
  }
  return model;
}

std::string accuracy_model_markdown(const AccuracyModel& model) {
  std::ostringstream md;
  md << "Relative error bound of one run (Δt, L, window W in strain, R replicas): "
        "a (Δt^p − Δt_ref^p) + b (1/L − 1/L_ref) + k/(√(W R) L) relative to the state's "
        "reference setting (its smallest Δt and largest L; zero below Δt_ref or above L_ref), "
        "upper bounds (weighted least-squares fit of the deviations + one standard error). "
        "Fitted from "
     << model.source << ".\n\n"
     << "| state | quantity | a | p | b [a] | k | e at Δt = 0.02, L = 60, W = 5 |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const ModelState& s : model.states)
    for (Quantity q : kQuantities) {
      const ErrorLaw& law = s[q];
      if (!law.compared) continue;
      md << fmt::format("| {} | {} | {:.3g} | {:.2g} | {:.3g} | {:.3g} | {:.1f} % |\n", s.text(),
                        symbol(q), law.dt_amplitude, law.dt_exponent, law.box_amplitude,
                        law.statistics, 100 * predicted_error(s, q, 0.02, 60.0, 5.0, 1.0));
    }
  return md.str();
}

}  // namespace spinshear::planning
