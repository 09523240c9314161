// The grid expansion: blocks × axes × overrides, a pure function of what the reader found.
#include "spinshear/runner/campaign_grid.hpp"

#include <algorithm>
#include <cmath>

namespace spinshear::runner::campaign_file {

double grid_runs(const GridBlock& block, std::uint64_t replicas,
                 const std::vector<Override>& overrides) {
  std::uint64_t most_replicas = replicas;
  for (const auto& o : overrides)
    if (o.valid && o.set.replicas) most_replicas = std::max(most_replicas, o.set.replicas->value);
  double runs = static_cast<double>(most_replicas);
  for (const auto& name : axes())
    if (const Axis* axis = block.axis(name)) runs *= static_cast<double>(axis->values.size());
  return runs;
}

namespace {
double real_of(const AxisValue& v) {
  return std::get<double>(v.value);
}
}  // namespace

void expand_grid(const std::vector<GridBlock>& blocks, const Settings& scene,
                 std::uint32_t scene_line, std::vector<Override>& overrides, std::uint64_t replicas,
                 const std::function<void(const GridPoint&)>& visit) {
  for (const GridBlock& block : blocks) {
    if (!block.valid) continue;
    std::vector<AxisValue> values[4];
    schema::TorqueForm form = schema::TorqueForm::tau;
    const char* names[3] = {"nu", "mu", "gamma_dot"};
    bool defaulted[3] = {false, false, false};
    for (int a = 0; a < 3; ++a) {
      if (const Axis* axis = block.axis(names[a])) {
        values[a] = axis->values;
      } else if (const auto* v = scene.find(names[a])) {
        values[a] = {{v->value, v->origin}};
      } else {
        // The registry's default, as `simulate` takes it: the point's value, and left out of
        // the settings so that resolve takes it (or a parameter that gives it, the initial
        // file for nu, does).
        defaulted[a] = true;
        const schema::Parameter* p = schema::find_parameter(names[a]);
        values[a] = {{p->default_value, Origin{scene_line, std::string("scene.") + names[a]}}};
      }
    }
    if (const Axis* axis = block.axis("tau")) {
      values[3] = axis->values;
    } else if (const Axis* scaled = block.axis("tau_scaled")) {
      values[3] = scaled->values;
      form = schema::TorqueForm::tau_scaled;
    } else if (const auto* v = scene.find("tau_scaled")) {
      values[3] = {{v->value, v->origin}};
      form = schema::TorqueForm::tau_scaled;
    } else if (const auto* t = scene.find("tau")) {
      values[3] = {{t->value, t->origin}};
    } else {
      values[3] = {{0.0, Origin{scene_line, "scene.tau"}}};
    }
    // The block's other axes, in the registry's order, and the value every other axis key has
    // at each of its points ([scene]'s or the registry's default), as conditions see them.
    std::vector<const Axis*> others;
    Point base;
    base.form = form;
    // A form of a group (warmup_time of the warm-up) given in [scene] or as an axis: the other
    // forms have no value, not their registry default, so that a condition on one of them does
    // not match a default the run does not have.
    auto other_form_given = [&](const std::string& name) {
      const schema::Parameter* p = schema::find_parameter(name);
      if (p == nullptr || p->group.empty()) return false;
      for (const schema::Parameter& q : schema::parameters())
        if (q.group == p->group && q.name != name && (scene.find(q.name) || block.axis(q.name)))
          return true;
      return false;
    };
    for (const auto& name : axes()) {
      if (is_point_coordinate(name)) continue;
      if (const Axis* axis = block.axis(name)) {
        others.push_back(axis);
        base.other_axes.push_back(name);
      } else if (const auto* v = scene.find(name)) {
        base.values[name] = v->value;
      } else if (const auto* p = schema::find_parameter(name);
                 !std::holds_alternative<std::monostate>(p->default_value) &&
                 !other_form_given(name)) {
        base.values[name] = p->default_value;
      }
    }
    std::vector<std::size_t> at(others.size(), 0);  // the odometer over the other axes
    for (const auto& nu : values[0])
      for (const auto& mu : values[1])
        for (const auto& gamma_dot : values[2])
          for (const auto& torque : values[3])
            for (bool more = true; more;) {
              GridPoint g;
              g.block = &block;
              Settings& s = g.settings;
              s = scene;
              if (!defaulted[0]) s.set_real("nu", real_of(nu), nu.origin);
              if (!defaulted[1]) s.set_real("mu", real_of(mu), mu.origin);
              if (!defaulted[2]) s.set_real("gamma_dot", real_of(gamma_dot), gamma_dot.origin);
              Point& p = g.point;
              p = base;
              p.nu = real_of(nu);
              p.mu = real_of(mu);
              p.gamma_dot = real_of(gamma_dot);
              s.values.erase("tau");
              s.values.erase("tau_scaled");
              if (form == schema::TorqueForm::tau) {
                s.set_real("tau", real_of(torque), torque.origin);
                p.tau = real_of(torque);
                p.tau_scaled =
                    p.gamma_dot > 0.0 ? p.tau / (p.gamma_dot * p.gamma_dot) : std::nan("");
              } else {
                s.set_real("tau_scaled", real_of(torque), torque.origin);
                p.tau_scaled = real_of(torque);
                p.tau = p.tau_scaled * p.gamma_dot * p.gamma_dot;
              }
              // An axis in one form replaces [scene]'s other form (a warm-up strain axis over
              // a warm-up time), as an override's setting does.
              Settings axis_values;
              for (std::size_t i = 0; i < others.size(); ++i) {
                const AxisValue& v = others[i]->values[at[i]];
                axis_values.values[others[i]->name] = {v.value, v.origin};
                p.values[others[i]->name] = v.value;
              }
              merge(s, axis_values);
              for (auto& o : overrides) {
                if (!o.valid) continue;
                if (!std::all_of(o.where.begin(), o.where.end(),
                                 [&](const Condition& c) { return matches(c, p, block.name); }))
                  continue;
                merge(s, o.set);
                g.overrides.push_back(o.index);
                ++o.matched;
              }
              g.replicas = s.replicas ? s.replicas->value : replicas;
              visit(g);
              // Next combination of the other axes, the last one fastest; done after the last.
              more = false;
              for (std::size_t i = others.size(); i-- > 0;) {
                if (++at[i] < others[i]->values.size()) {
                  more = true;
                  break;
                }
                at[i] = 0;
              }
            }
  }
}

}  // namespace spinshear::runner::campaign_file
