#include "spinshear/planning/cost_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "spinshear/analysis/effective_roughness.hpp"
#include "spinshear/analysis/plots.hpp"
#include "spinshear/analysis/run_points.hpp"
#include "spinshear/analysis/series_analysis.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/parameters.hpp"

namespace spinshear::planning {

using namespace analysis;
using schema::fixed;
using schema::significant;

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
    case Knob::warmup:
      return "warmup";
  }
  return "?";
}

const char* name(Quantity quantity) {
  switch (quantity) {
    case Quantity::sigma_plus:
      return "sigma_plus";
    case Quantity::sigma_minus:
      return "sigma_minus";
    case Quantity::pressure:
      return "p";
    case Quantity::Phi:
      return "Phi";
    case Quantity::temperature:
      return "T";
    case Quantity::g0:
      return "g0";
    case Quantity::beta_eff:
      return "beta_eff";
  }
  return "?";
}

const char* symbol(Quantity quantity) {
  switch (quantity) {
    case Quantity::sigma_plus:
      return "σ̃_+";
    case Quantity::sigma_minus:
      return "σ̃_−";
    case Quantity::pressure:
      return "p̃";
    case Quantity::Phi:
      return "Φ̃";
    case Quantity::temperature:
      return "T̃";
    case Quantity::g0:
      return "g0";
    case Quantity::beta_eff:
      return "β_eff";
  }
  return "?";
}

double tolerance_of(Quantity quantity, double base) {
  return quantity == Quantity::beta_eff ? 2.0 * base : base;
}

const char* unit(Knob knob, const RunRecord& run) {
  switch (knob) {
    case Knob::time_step:
      return "t_col";
    case Knob::box:
      return "a";
    case Knob::window:
    case Knob::warmup:
      return run.gamma_dot > 0 ? "strain" : "t_col";
    case Knob::sampling:
      return "steps";
    case Knob::friction:
      return "rule";
  }
  return "";
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
    case Knob::warmup: {
      const double time = static_cast<double>(r.warmup_steps) * r.dt;
      return r.gamma_dot > 0 ? time * r.gamma_dot : time;
    }
  }
  return 0;
}

// Larger is more accurate for the box and the window, smaller for Δt and the interval, and the
// capped rule beats the raw sign law.
double accuracy_rank(Knob knob, double value) {
  switch (knob) {
    case Knob::box:
    case Knob::window:
    case Knob::warmup:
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

// The physical state of a run: ν, μ, γ̇, τ̃ and every other state parameter of the registry
// that is not one of the knobs (e, the contact laws, the sizes…), so that runs of two states are
// never replicas of one setting.
std::string state_of(const RunRecord& r) {
  std::string text =
      std::isfinite(r.tau_scaled)
          ? fmt::format("nu = {:.4g}, mu = {:.4g}, gamma_dot = {:.4g}, tau_scaled = {:.4g}",
                        r.nu_requested, r.mu, r.gamma_dot, r.tau_scaled)
          : fmt::format("nu = {:.4g}, mu = {:.4g}, gamma_dot = {:.4g}, tau = {:.4g}",
                        r.nu_requested, r.mu, r.gamma_dot, r.tau);
  static const std::vector<std::string> kStatedOrKnobs = {"nu",
                                                          "mu",
                                                          "gamma_dot",
                                                          "tau",
                                                          "tau_scaled",
                                                          "dt",
                                                          "box",
                                                          "friction",
                                                          "sample_interval",
                                                          "warmup_strain",
                                                          "warmup_time",
                                                          "measure_strain",
                                                          "measure_time"};
  for (const schema::Parameter* p : schema::state_parameters()) {
    if (std::find(kStatedOrKnobs.begin(), kStatedOrKnobs.end(), p->name) != kStatedOrKnobs.end())
      continue;
    const auto it = r.state.find(p->column);
    if (it == r.state.end()) continue;
    if (const auto* x = std::get_if<double>(&it->second); x && std::isnan(*x)) continue;
    if (schema::same_value(it->second, p->default_value)) continue;  // the seed's: not named
    text += ", " + p->name + " = " + analysis::state_value_text(it->second);
  }
  return text;
}

// The settings of a run: every knob's value.
using Setting = std::array<double, kKnobCount>;

Setting setting_of(const RunRecord& r) {
  Setting s{};
  for (std::size_t k = 0; k < kKnobCount; ++k) s[k] = knob_value(kKnobs[k], r);
  return s;
}

bool same_setting(const Setting& a, const Setting& b) {
  for (std::size_t k = 0; k < kKnobCount; ++k)
    if (!same(a[k], b[k])) return false;
  return true;
}

// |Φ − D − D_n| / (D + D_n): the residual over all the dissipation, the dashpot's D_n included
// (0 at e = 1, where this is |Φ − D| / D).
Estimate energy_balance_of(const RunRecord& r) {
  const Estimate residual = r.raw("energy_balance_residual");
  const Estimate friction = r.raw("dissipation");
  const Estimate normal = r.raw("dissipation_normal");
  if (!residual.available() || !friction.available()) return {};
  const double dissipation = friction.mean + (normal.available() ? normal.mean : 0.0);
  if (!(dissipation > 0)) return {};
  return {std::abs(residual.mean) / dissipation, residual.error / dissipation};
}

double mean_of(const std::vector<double>& x) {
  double sum = 0;
  for (double v : x) sum += v;
  return x.empty() ? kNaN : sum / static_cast<double>(x.size());
}

// The replicas of one setting: the mean of their values, its block-average error
// sqrt(Σ σ_i²)/n, and the standard deviation of the values.
struct ReplicaValue {
  Estimate mean;
  double spread = kNaN;
  std::size_t n = 0;
  // The standard error of the mean: the larger of the spread's and the blocks'.
  double standard_error() const {
    const double from_spread = n >= 2 ? spread / std::sqrt(static_cast<double>(n)) : kNaN;
    const double from_blocks = mean.error;
    if (!std::isfinite(from_spread)) return std::isfinite(from_blocks) ? from_blocks : 0.0;
    if (!std::isfinite(from_blocks)) return from_spread;
    return std::max(from_spread, from_blocks);
  }
};

ReplicaValue replica_value(const std::vector<const RunRecord*>& runs, Quantity q) {
  std::vector<double> values;
  double variance = 0;
  bool errors = true;
  for (const RunRecord* r : runs) {
    const Estimate e = measured(*r, q);
    if (!e.available()) continue;
    values.push_back(e.mean);
    if (std::isfinite(e.error))
      variance += e.error * e.error;
    else
      errors = false;
  }
  ReplicaValue v;
  v.n = values.size();
  if (values.empty()) return v;
  const double n = static_cast<double>(values.size());
  v.mean.mean = mean_of(values);
  v.mean.error = errors ? std::sqrt(variance) / n : kNaN;
  if (values.size() >= 2) {
    double s = 0;
    for (double x : values) s += (x - v.mean.mean) * (x - v.mean.mean);
    v.spread = std::sqrt(s / (n - 1.0));
  }
  return v;
}

}  // namespace

Estimate measured(const RunRecord& run, Quantity quantity) {
  switch (quantity) {
    case Quantity::sigma_plus:
      return run.bagnold("sigma_plus");
    case Quantity::sigma_minus:
      return run.bagnold("sigma_minus");
    case Quantity::pressure:
      return run.bagnold("pressure");
    case Quantity::Phi:
      return run.bagnold("Phi");
    case Quantity::temperature:
      return run.bagnold("T_t");
    case Quantity::g0:
      return run.raw("g0");
    case Quantity::beta_eff: {
      // §9 on this run alone: the β at which Lun's theory gives its σ_+ (and σ_− with torque).
      if (!(run.gamma_dot > 0)) return {};
      RunPoint point = point_of(run);
      point.nu = run.nu;
      point.runs = {&run};
      const std::vector<ShearRunStresses> inputs = roughness_inputs({&point}, nullptr, nullptr);
      if (inputs.empty()) return {};
      try {
        const EffectiveRoughness fit = fit_effective_roughness(inputs);
        // Pinned at β = ±1 the fit says only that Lun's theory wants a β beyond the range:
        // no value to compare.
        if (fit.at_bound()) return {};
        return {fit.beta_eff, kNaN};
      } catch (const std::invalid_argument&) {
        return {};
      }
    }
  }
  return {};
}

double cost_seconds(const CostPoint& point) {
  return std::isfinite(point.cpu_seconds) ? point.cpu_seconds : point.wall_seconds;
}

bool within(const CostPoint& point, const CostSeries& series, double tolerance) {
  for (Quantity q : kQuantities) {
    if (!series.compared[static_cast<std::size_t>(q)]) continue;
    const Estimate& d = point[q].deviation;
    if (!d.available()) return false;
    const double noise = std::isfinite(d.error) ? d.error : 0.0;
    if (std::abs(d.mean) + noise > tolerance_of(q, tolerance)) return false;
  }
  return true;
}

std::vector<CostState> CostReport::states() const {
  std::vector<CostState> out;
  for (const CostSeries& s : series) {
    if (out.empty() || out.back().state != s.state)
      out.push_back({s.state, s.points.front().run, {}});
    out.back().series.push_back(&s);
  }
  return out;
}

namespace {

using Replicas = std::vector<const RunRecord*>;
using Settings = std::vector<std::pair<Setting, Replicas>>;

// The settings of a state, each with its replicas, in the order of the runs.
Settings settings_of(const Replicas& runs) {
  Settings settings;
  for (const RunRecord* r : runs) {
    const auto s = setting_of(*r);
    auto it = std::find_if(settings.begin(), settings.end(),
                           [&](const auto& x) { return same_setting(x.first, s); });
    if (it == settings.end())
      settings.push_back({s, {r}});
    else
      it->second.push_back(r);
  }
  return settings;
}

// The baseline: the most common value of every knob over the settings.
Setting baseline_of(const Settings& settings) {
  Setting baseline{};
  for (std::size_t k = 0; k < kKnobCount; ++k) {
    std::vector<std::pair<double, int>> counts;
    for (const auto& [s, replicas] : settings) {
      auto it = std::find_if(counts.begin(), counts.end(),
                             [&](const auto& c) { return same(c.first, s[k]); });
      if (it == counts.end())
        counts.emplace_back(s[k], 1);
      else
        ++it->second;
    }
    baseline[k] = std::max_element(counts.begin(), counts.end(), [](const auto& a, const auto& b) {
                    return a.second < b.second;
                  })->first;
  }
  return baseline;
}

// The point of one knob value: its replicas, and what one run of them costs.
CostPoint point_of(Knob knob, const Setting& s, std::size_t k, const Replicas& replicas) {
  CostPoint point;
  point.knob = knob;
  point.value = s[k];
  point.value_text = text_of(knob, point.value);
  point.runs = replicas;
  point.run = replicas.front();
  point.particle_steps =
      static_cast<double>(point.run->particles) * static_cast<double>(point.run->steps);
  std::vector<double> cpu, wall;
  for (const RunRecord* r : replicas) {
    cpu.push_back(r->cpu_seconds);
    wall.push_back(r->wall_seconds);
  }
  point.cpu_seconds = mean_of(cpu);  // NaN when a replica has none
  point.wall_seconds = mean_of(wall);
  return point;
}

// The series of knob k: the settings that differ from the baseline in k alone, from the
// cheapest to the most accurate value.
CostSeries knob_series(const std::string& state, std::size_t k, const Settings& settings,
                       const Setting& baseline) {
  const Knob knob = kKnobs[k];
  CostSeries series;
  series.state = state;
  series.knob = knob;
  for (const auto& [s, replicas] : settings) {
    bool others_at_baseline = true;
    for (std::size_t other = 0; other < kKnobCount; ++other)
      if (other != k && !same(s[other], baseline[other])) others_at_baseline = false;
    if (others_at_baseline) series.points.push_back(point_of(knob, s, k, replicas));
  }
  std::sort(series.points.begin(), series.points.end(),
            [knob](const CostPoint& a, const CostPoint& b) {
              return accuracy_rank(knob, a.value) < accuracy_rank(knob, b.value);
            });
  return series;
}

// Every quantity of every point against the series' reference, its most accurate point: the
// deviation with the noise of the difference, and the replicas' spread.
void compare_to_reference(CostSeries& series) {
  CostPoint& best = series.points.back();
  best.reference = true;
  for (Quantity q : kQuantities) {
    const std::size_t iq = static_cast<std::size_t>(q);
    const ReplicaValue ref = replica_value(best.runs, q);
    const double scale = std::abs(ref.mean.mean);
    const double se_ref = ref.standard_error();
    // A reference without a noise estimate (one run of β_eff, which has no block error,
    // left when its replicas' fits sit on a bound) cannot tell a bias from noise.
    series.compared[iq] =
        ref.mean.available() && se_ref > 0.0 && scale > 5.0 * se_ref && scale > 0.0;
    for (CostPoint& p : series.points) {
      const ReplicaValue v = p.reference ? ref : replica_value(p.runs, q);
      CostPoint::Compared& c = p.quantities[iq];
      c.value = v.mean;
      if (!series.compared[iq] || !v.mean.available()) continue;
      c.spread = v.spread / scale;
      const double se = v.standard_error();
      c.deviation = p.reference ? Estimate{0.0, se_ref / scale}
                                : Estimate{(v.mean.mean - ref.mean.mean) / scale,
                                           std::hypot(se, se_ref) / scale};
    }
  }
}

// |Φ − D − D_n| / (D + D_n) of every point, the mean over its replicas.
void add_energy_balance(CostSeries& series) {
  for (CostPoint& p : series.points) {
    Estimate sum{0.0, 0.0};
    std::size_t n = 0;
    for (const RunRecord* r : p.runs) {
      const Estimate e = energy_balance_of(*r);
      if (!e.available()) continue;
      sum.mean += e.mean;
      sum.error += std::isfinite(e.error) ? e.error * e.error : 0.0;
      ++n;
    }
    if (n > 0)
      p.energy_balance = {sum.mean / static_cast<double>(n),
                          std::sqrt(sum.error) / static_cast<double>(n)};
  }
}

// The report's table: one row per point of every series.
void fill_table(CostReport& report) {
  Table& t = report.table;
  t.column("state", "", "nu, mu, gamma_dot and the torque of the series")
      .column("knob", "", "the knob varied: dt, box, window, sample_interval, friction, warmup")
      .column("value", "", "its value")
      .column("value_unit", "", "the value's unit: t_col, a, strain, rule")
      .column("reference", "1", "1 for the knob's most accurate setting")
      .column("replicas", "1", "runs of this setting")
      .column("run_id", "", "the first replica")
      .column("N", "1", "particles")
      .column("particle_steps", "1", "N x steps of one run")
      .column("cpu_seconds", "s", "CPU seconds of one run (replica mean, all sessions)")
      .column("wall_seconds", "s", "wall clock of one run (replica mean, all sessions)");
  for (Quantity q : kQuantities) {
    const std::string column = name(q);
    t.column_with_error(column, "1", std::string("replica mean of ") + column);
    t.column_with_error(column + "_deviation", "1",
                        "(x - x_ref) / |x_ref| with the noise of that difference");
    t.column(column + "_spread", "1", "standard deviation of the replicas / |x_ref|");
  }
  t.column_with_error("energy_balance", "1", "|Phi - D - D_n| / (D + D_n), replica mean");
  for (const CostSeries& s : report.series)
    for (const CostPoint& p : s.points) {
      t.row()
          .set("state", s.state)
          .set("knob", std::string(name(s.knob)))
          .set("value", p.knob == Knob::friction ? Cell{p.value_text} : Cell{p.value})
          .set("value_unit", std::string(unit(s.knob, *p.run)))
          .set("reference", static_cast<std::int64_t>(p.reference))
          .set("replicas", static_cast<std::int64_t>(p.runs.size()))
          .set("run_id", p.run->run_id)
          .set("N", static_cast<std::int64_t>(p.run->particles))
          .set("particle_steps", p.particle_steps)
          .set("cpu_seconds", p.cpu_seconds)
          .set("wall_seconds", p.wall_seconds)
          .set("energy_balance", p.energy_balance);
      for (Quantity q : kQuantities) {
        const std::string column = name(q);
        t.set(column, p[q].value);
        t.set(column + "_deviation", p[q].deviation);
        t.set(column + "_spread", p[q].spread);
      }
      for (const RunRecord* r : p.runs) t.run_ids.push_back(r->run_id);
    }
}

// Per series and tolerance, the cheapest point within it.
void recommend(CostReport& report, const std::vector<double>& tolerances) {
  for (const CostSeries& s : report.series)
    for (double tolerance : tolerances) {
      Recommendation rec{s.state, s.knob, tolerance, nullptr, &s.points.back()};
      for (const CostPoint& p : s.points) {
        if (!within(p, s, tolerance)) continue;
        if (rec.choice == nullptr || cost_seconds(p) < cost_seconds(*rec.choice)) rec.choice = &p;
      }
      report.recommendations.push_back(rec);
    }
}

}  // namespace

CostReport cost_report(const Campaign& campaign, const CostReportOptions& options) {
  CostReport report;
  std::map<std::string, Replicas> states;
  for (const RunRecord& r : campaign.runs) states[state_of(r)].push_back(&r);
  for (const auto& [state, runs] : states) {
    const Settings settings = settings_of(runs);
    if (settings.size() < 2) {
      report.notes.push_back(state + ": a single setting, nothing to compare");
      continue;
    }
    const Setting baseline = baseline_of(settings);
    for (std::size_t k = 0; k < kKnobCount; ++k) {
      CostSeries series = knob_series(state, k, settings, baseline);
      if (series.points.size() < 2) continue;
      compare_to_reference(series);
      add_energy_balance(series);
      report.series.push_back(std::move(series));
    }
  }
  if (report.series.empty())
    throw std::invalid_argument(
        "no state has two settings that differ in one knob (dt, box, window, sample_interval, "
        "friction, warmup): run campaigns/accuracy.toml, or a campaign like it");
  fill_table(report);
  recommend(report, options.tolerances);
  return report;
}

}  // namespace spinshear::planning
