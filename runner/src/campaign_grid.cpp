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
        values[a] = {{std::get<double>(v->value), v->origin}};
      } else {
        // The registry's default, as `simulate` takes it: the point's value, and left out of
        // the settings so that resolve takes it (or a parameter that gives it, the initial
        // file for nu, does).
        defaulted[a] = true;
        const schema::Parameter* p = schema::find_parameter(names[a]);
        values[a] = {{std::get<double>(p->default_value),
                      Origin{scene_line, std::string("scene.") + names[a]}}};
      }
    }
    if (const Axis* axis = block.axis("tau")) {
      values[3] = axis->values;
    } else if (const Axis* scaled = block.axis("tau_scaled")) {
      values[3] = scaled->values;
      form = schema::TorqueForm::tau_scaled;
    } else if (const auto* v = scene.find("tau_scaled")) {
      values[3] = {{std::get<double>(v->value), v->origin}};
      form = schema::TorqueForm::tau_scaled;
    } else if (const auto* t = scene.find("tau")) {
      values[3] = {{std::get<double>(t->value), t->origin}};
    } else {
      values[3] = {{0.0, Origin{scene_line, "scene.tau"}}};
    }
    for (const auto& nu : values[0])
      for (const auto& mu : values[1])
        for (const auto& gamma_dot : values[2])
          for (const auto& torque : values[3]) {
            GridPoint g;
            g.block = &block;
            Settings& s = g.settings;
            s = scene;
            if (!defaulted[0]) s.set_real("nu", nu.value, nu.origin);
            if (!defaulted[1]) s.set_real("mu", mu.value, mu.origin);
            if (!defaulted[2]) s.set_real("gamma_dot", gamma_dot.value, gamma_dot.origin);
            Point& p = g.point;
            p.nu = nu.value;
            p.mu = mu.value;
            p.gamma_dot = gamma_dot.value;
            p.form = form;
            s.values.erase("tau");
            s.values.erase("tau_scaled");
            if (form == schema::TorqueForm::tau) {
              s.set_real("tau", torque.value, torque.origin);
              p.tau = torque.value;
              p.tau_scaled = gamma_dot.value > 0.0
                                 ? torque.value / (gamma_dot.value * gamma_dot.value)
                                 : std::nan("");
            } else {
              s.set_real("tau_scaled", torque.value, torque.origin);
              p.tau_scaled = torque.value;
              p.tau = torque.value * gamma_dot.value * gamma_dot.value;
            }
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
          }
  }
}

}  // namespace spinshear::runner::campaign_file
