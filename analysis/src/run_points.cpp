#include "spinshear/analysis/run_points.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

namespace spinshear::analysis {

namespace {

bool same(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
}

bool same_value(const schema::ParameterValue& a, const schema::ParameterValue& b) {
  const auto* x = std::get_if<double>(&a);
  const auto* y = std::get_if<double>(&b);
  if (x && y) return same(*x, *y);
  return a == b;
}

// Every column of `a` but those `skip` names has the same value in `b`.
template <class Skip>
bool same_state(const State& a, const State& b, Skip skip) {
  for (const auto& [column, value] : a) {
    if (skip(column)) continue;
    const auto it = b.find(column);
    if (it == b.end() || !same_value(value, it->second)) return false;
  }
  return true;
}

template <class Get>
Estimate replica_average(const std::vector<const RunRecord*>& runs, Get get) {
  double sum = 0.0, variance = 0.0;
  std::size_t n = 0;
  for (const RunRecord* r : runs) {
    const Estimate e = get(*r);
    if (!e.available()) continue;
    sum += e.mean;
    variance += e.error * e.error;  // NaN propagates: an error missing in one replica
    ++n;
  }
  Estimate average;
  if (n == 0) return average;
  const double count = static_cast<double>(n);
  average.mean = sum / count;
  average.error = std::sqrt(variance) / count;
  return average;
}

}  // namespace

Estimate RunPoint::raw(std::string_view observable) const {
  return replica_average(runs, [&](const RunRecord& r) { return r.raw(observable); });
}

Estimate RunPoint::bagnold(std::string_view observable) const {
  return replica_average(runs, [&](const RunRecord& r) { return r.bagnold(observable); });
}

Estimate RunPoint::g0_pair_distribution() const {
  return replica_average(runs, [](const RunRecord& r) {
    Estimate e;
    if (r.g0_pair_distribution) {
      e.mean = r.g0_pair_distribution->g0;
      e.error = r.g0_pair_distribution->g0_error;
    }
    return e;
  });
}

std::vector<const RunCollisions*> RunPoint::collisions() const {
  std::vector<const RunCollisions*> c;
  for (const RunRecord* r : runs)
    if (r->collisions) c.push_back(&*r->collisions);
  return c;
}

std::vector<std::string> RunPoint::run_ids() const {
  std::vector<std::string> ids;
  for (const RunRecord* r : runs) ids.push_back(r->run_id);
  return ids;
}

std::vector<std::string> Series::run_ids() const {
  std::vector<std::string> ids;
  for (const RunPoint* p : points)
    for (auto& id : p->run_ids()) ids.push_back(std::move(id));
  return ids;
}

bool state_before(const State& a, const State& b) {
  static const std::vector<std::string> order = [] {
    std::vector<std::string> columns, last;
    for (const schema::Parameter* p : schema::state_parameters())
      (is_abscissa(p->column) ? last : columns).push_back(p->column);
    columns.insert(columns.end(), last.begin(), last.end());
    return columns;
  }();
  for (const auto& column : order) {
    const auto x = a.find(column), y = b.find(column);
    if (x == a.end() || y == b.end() || same_value(x->second, y->second)) continue;
    return x->second < y->second;
  }
  return false;
}

bool is_abscissa(std::string_view column) {
  return column == "gamma_dot" || column == "tau";
}

bool matches(double value, double wanted, double tolerance) {
  return std::abs(value - wanted) <= tolerance;
}

RunPoint point_of(const RunRecord& r) {
  RunPoint p;
  p.nu_requested = r.nu_requested;
  p.mu = r.mu;
  p.gamma_dot = r.gamma_dot;
  p.tau = r.tau;
  p.tau_scaled = r.tau_scaled;
  p.box = r.box;
  p.dt = r.dt;
  p.restitution = r.restitution;
  p.friction_rule = r.friction_rule;
  p.state = r.state;
  p.monodisperse = r.monodisperse();
  return p;
}

std::vector<RunPoint> group_replicas(const std::vector<RunRecord>& runs) {
  std::vector<RunPoint> points;
  for (const RunRecord& r : runs) {
    auto it = std::find_if(points.begin(), points.end(), [&](const RunPoint& p) {
      return same_state(p.state, r.state, [](const std::string&) { return false; });
    });
    if (it == points.end()) {
      points.push_back(point_of(r));
      it = points.end() - 1;
    }
    it->runs.push_back(&r);
  }
  for (RunPoint& p : points) {
    double nu = 0.0;
    for (const RunRecord* r : p.runs) nu += r->nu;
    p.nu = nu / static_cast<double>(p.runs.size());
  }
  std::sort(points.begin(), points.end(),
            [](const RunPoint& a, const RunPoint& b) { return state_before(a.state, b.state); });
  return points;
}

namespace {

bool is_resolution(std::string_view column) {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> out;
    for (const schema::Parameter* p : schema::state_parameters())
      if (p->resolution) out.push_back(p->column);
    return out;
  }();
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

// The resolution columns (Δt, L) that the study varies at one physical point: two points that
// agree in every other state column, γ̇ and τ̃ too, but differ in it. A resolution study keeps
// its values apart; a planned study, which picks Δt and L per point, does not split a series.
std::vector<std::string> swept_resolutions(const std::vector<RunPoint>& points,
                                           const MatchOptions& options) {
  std::vector<std::string> swept;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const RunPoint &a = points[i], &b = points[j];
      if (!matches(a.nu_requested, b.nu_requested, options.nu_tolerance) ||
          !matches(a.mu, b.mu, options.mu_tolerance))
        continue;
      auto physical = [](const std::string& column) {
        return column == "nu_requested" || column == "mu" || is_resolution(column);
      };
      if (!same_state(a.state, b.state, physical)) continue;
      for (const auto& [column, value] : a.state) {
        if (!is_resolution(column)) continue;
        const auto other = b.state.find(column);
        if (other != b.state.end() && !same_value(value, other->second) &&
            std::find(swept.begin(), swept.end(), column) == swept.end())
          swept.push_back(column);
      }
    }
  return swept;
}

}  // namespace

std::vector<Series> group_series(const std::vector<RunPoint>& points, const MatchOptions& options) {
  const std::vector<std::string> swept = swept_resolutions(points, options);
  // The columns a series does not hold: its abscissae, and the resolutions chosen per point.
  auto within = [&swept](const std::string& column) {
    return is_abscissa(column) ||
           (is_resolution(column) && std::find(swept.begin(), swept.end(), column) == swept.end());
  };
  std::vector<Series> series;
  for (const RunPoint& p : points) {
    auto key = [&within](const std::string& column) {
      return within(column) || column == "nu_requested" || column == "mu";
    };
    auto it = std::find_if(series.begin(), series.end(), [&](const Series& s) {
      return matches(p.nu_requested, s.nu_requested, options.nu_tolerance) &&
             matches(p.mu, s.mu, options.mu_tolerance) && same_state(s.state, p.state, key);
    });
    if (it == series.end()) {
      Series s{p.nu_requested, p.mu, p.restitution, p.state, p.monodisperse, {}};
      for (auto c = s.state.begin(); c != s.state.end();)
        c = within(c->first) ? s.state.erase(c) : std::next(c);
      series.push_back(std::move(s));
      it = series.end() - 1;
    }
    it->points.push_back(&p);
  }
  std::sort(series.begin(), series.end(),
            [](const Series& a, const Series& b) { return state_before(a.state, b.state); });
  return series;
}

std::optional<LunInputs> lun_inputs(const RunPoint& point, double beta, std::string* why) {
  const Estimate T_t = point.raw("T_t"), T_r = point.raw("T_r"), g0 = point.raw("g0");
  auto fail = [&](const std::string& reason) -> std::optional<LunInputs> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!point.monodisperse)
    return fail("not applicable: Lun's theory is for disks of one size, these are " +
                point.runs.front()->size_distribution);
  if (!g0.available()) return fail("no g0 (the run recorded no g(r))");
  if (!T_t.available() || !(T_t.mean > 0.0)) return fail("no positive T_t");
  if (!T_r.available()) return fail("no T_r");
  if (!std::isfinite(beta)) return fail("no roughness beta");
  LunInputs in;
  in.d = 2;
  in.e = point.restitution;  // the run's normal restitution (§2: the dashpot sets e)
  in.K = 0.5;
  in.beta = beta;
  in.nu = point.nu;
  in.g0 = g0.mean;
  in.T_t = T_t.mean;
  in.T_r = std::max(0.0, T_r.mean);
  in.rho = point.nu / std::numbers::pi;  // ρ = m n, n = N/L² = ν/(π a²)
  in.a = 1.0;
  return in;
}

std::optional<LunStresses> lun_bagnold_stresses(const RunPoint& point, double beta,
                                                std::string* why) {
  if (!point.sheared()) {
    if (why) *why = "gamma_dot = 0: no Bagnold normalisation";
    return std::nullopt;
  }
  const auto inputs = lun_inputs(point, beta, why);
  if (!inputs) return std::nullopt;
  const Estimate R = point.raw("R");
  if (!R.available()) {
    if (why) *why = "no measured R";
    return std::nullopt;
  }
  LunStresses s = lun_simple_shear_stresses(*inputs, point.gamma_dot, R.mean);
  const double scale = 1.0 / (point.gamma_dot * point.gamma_dot);
  s.sigma_plus_kinetic *= scale;
  s.sigma_plus_collisional *= scale;
  s.sigma_plus *= scale;
  s.sigma_minus *= scale;
  return s;
}

}  // namespace spinshear::analysis
