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

namespace {
bool may_be_axis(const schema::Parameter& p) {
  if (p.scope != schema::ParameterScope::everywhere || p.identity_key.empty()) return false;
  if (p.name.starts_with("record.")) return false;
  return p.type != schema::ParameterType::path && p.type != schema::ParameterType::flag &&
         p.type != schema::ParameterType::fractions;
}
}  // namespace

const std::vector<std::string>& axes() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& p : schema::parameters())
      if (p.axis) n.push_back(p.name);
    for (const auto& p : schema::parameters())
      if (!p.axis && may_be_axis(p)) n.push_back(p.name);
    return n;
  }();
  return names;
}

bool is_axis(const std::string& key) {
  return std::find(axes().begin(), axes().end(), key) != axes().end();
}

bool is_point_coordinate(const std::string& key) {
  const schema::Parameter* p = schema::find_parameter(key);
  return p != nullptr && p->axis;
}

const Axis* GridBlock::axis(const std::string& name_of_axis) const {
  for (const auto& a : axes)
    if (a.name == name_of_axis) return &a;
  return nullptr;
}

schema::ParameterValue Point::value(const std::string& key) const {
  if (key == "nu") return nu;
  if (key == "mu") return mu;
  if (key == "gamma_dot") return gamma_dot;
  if (key == "tau") return tau;
  if (key == "tau_scaled") return tau_scaled;
  auto it = values.find(key);
  return it == values.end() ? schema::ParameterValue() : it->second;
}

std::string Point::describe() const {
  std::string text = "nu = " + significant(nu, 10) + ", mu = " + significant(mu, 10) +
                     ", gamma_dot = " + significant(gamma_dot, 10) + ", ";
  text += form == schema::TorqueForm::tau ? "tau = " + significant(tau, 10)
                                          : "tau_scaled = " + significant(tau_scaled, 10);
  for (const auto& name : other_axes) text += ", " + name + " = " + schema::to_text(value(name));
  return text;
}

namespace {
// A number of either kind as a double; NaN for a name or nothing.
double number_of(const schema::ParameterValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* c = std::get_if<std::uint64_t>(&v)) return static_cast<double>(*c);
  return std::nan("");
}
}  // namespace

bool matches(const Condition& c, const Point& p, const std::string& grid) {
  if (c.key == "grid") return std::find(c.grids.begin(), c.grids.end(), grid) != c.grids.end();
  const schema::ParameterValue value = p.value(c.key);
  if (const auto* name = std::get_if<std::string>(&value)) {
    // A table value (size_distribution) in any spelling: "bidisperse,ratio=1.4,fraction=0.5"
    // and the TOML table { kind = "bidisperse", ... } are one value.
    const schema::Parameter* parameter = schema::find_parameter(c.key);
    auto canonical = [parameter](const std::string& text) {
      if (parameter == nullptr || !parameter->canonical_text) return text;
      try {
        return parameter->canonical_text(text);
      } catch (const std::exception&) {
        return text;  // not a value of it: compared as written, so it matches nothing else
      }
    };
    const std::string mine = canonical(*name);
    return std::any_of(c.values.begin(), c.values.end(), [&](const schema::ParameterValue& w) {
      const auto* other = std::get_if<std::string>(&w);
      return other != nullptr && canonical(*other) == mine;
    });
  }
  const double v = number_of(value);
  if (!std::isfinite(v)) return false;
  if (!c.values.empty())
    return std::any_of(c.values.begin(), c.values.end(), [v](const schema::ParameterValue& w) {
      return same_value(v, number_of(w));
    });
  if (c.minimum && !(v >= *c.minimum || same_value(v, *c.minimum))) return false;
  if (c.maximum && !(v <= *c.maximum || same_value(v, *c.maximum))) return false;
  return true;
}

}  // namespace spinshear::runner::campaign_file
