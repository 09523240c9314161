// The settings of a run and the matching of overrides (campaign_grid.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "spinshear/runner/campaign_grid.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::runner::campaign_file {

using schema::significant;

namespace {
bool same_value(double a, double b) {
  return a == b || std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}
}  // namespace

const Sourced<schema::ParameterValue>* Settings::find(const std::string& name) const {
  auto it = values.find(name);
  return it == values.end() ? nullptr : &it->second;
}

void Settings::set_real(const std::string& name, double value, const Origin& origin) {
  values[name] = Sourced<schema::ParameterValue>{value, origin};
}

void merge(Settings& base, const Settings& top) {
  std::set<std::string> replaced;
  for (const auto& [name, value] : top.values)
    if (const auto* p = schema::find_parameter(name); p && !p->group.empty())
      replaced.insert(p->group);
  for (const auto& p : schema::parameters())
    if (!p.group.empty() && replaced.contains(p.group)) base.values.erase(p.name);
  for (const auto& [name, value] : top.values) base.values[name] = value;
  if (top.replicas) base.replicas = top.replicas;
}

const std::vector<std::string>& axes() {
  static const std::vector<std::string> names = {"nu", "mu", "gamma_dot", "tau", "tau_scaled"};
  return names;
}

bool is_axis(const std::string& key) {
  return std::find(axes().begin(), axes().end(), key) != axes().end();
}

const Axis* GridBlock::axis(const std::string& name_of_axis) const {
  for (const auto& a : axes)
    if (a.name == name_of_axis) return &a;
  return nullptr;
}

double Point::value(const std::string& key) const {
  if (key == "nu") return nu;
  if (key == "mu") return mu;
  if (key == "gamma_dot") return gamma_dot;
  if (key == "tau") return tau;
  return tau_scaled;
}

std::string Point::describe() const {
  std::string text = "nu = " + significant(nu, 10) + ", mu = " + significant(mu, 10) +
                     ", gamma_dot = " + significant(gamma_dot, 10) + ", ";
  text += form == schema::TorqueForm::tau ? "tau = " + significant(tau, 10)
                                          : "tau_scaled = " + significant(tau_scaled, 10);
  return text;
}

bool matches(const Condition& c, const Point& p, const std::string& grid) {
  if (c.key == "grid") return std::find(c.grids.begin(), c.grids.end(), grid) != c.grids.end();
  const double v = p.value(c.key);
  if (!std::isfinite(v)) return false;
  if (!c.values.empty())
    return std::any_of(c.values.begin(), c.values.end(),
                       [v](double w) { return same_value(v, w); });
  if (c.minimum && !(v >= *c.minimum || same_value(v, *c.minimum))) return false;
  if (c.maximum && !(v <= *c.maximum || same_value(v, *c.maximum))) return false;
  return true;
}

}  // namespace spinshear::runner::campaign_file
