#include "spinshear/runner/run_row.hpp"

#include <set>
#include <vector>

#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/window_target.hpp"

namespace spinshear::runner {

using namespace schema;

namespace {

// A parameter's value in its column's type: a count as an INTEGER (or as decimal TEXT, for the
// 64-bit unsigned seed), a flag as 0 or 1.
ColumnValue column_value(const Parameter& p, const ParameterValue& value) {
  if (const auto* real = std::get_if<double>(&value)) return *real;
  if (const auto* count = std::get_if<std::uint64_t>(&value)) {
    if (p.column_type == ColumnType::text) return std::to_string(*count);
    return *count;
  }
  if (const auto* flag = std::get_if<bool>(&value)) return std::int64_t{*flag};
  if (const auto* text = std::get_if<std::string>(&value)) return *text;
  return std::monostate{};
}

}  // namespace

RunRow run_row(const RunSpec& spec) {
  RunRow row;
  row.run_id = spec.id();
  row.canonical = spec.canonical();
  row.legacy_run_id = spec.legacy_id();
  row.legacy_canonical = spec.legacy_canonical();
  row.particles = spec.scene.particle_count();
  row.columns.emplace_back("nu", spec.scene.realised_nu());
  row.columns.emplace_back("torque_given_as",
                           std::string(spec.torque_form == TorqueForm::tau ? "tau" : "tau_scaled"));
  // The parameters' columns come from the registry: the first parameter of a column gives it.
  std::set<std::string> seen;
  for (const Parameter& p : parameters())
    if (!p.column.empty() && seen.insert(p.column).second)
      row.columns.emplace_back(p.column, column_value(p, p.stored(spec)));
  // warmup_steps is the first window's warm-up here; the runner updates it to the one taken.
  row.columns.emplace_back("warmup_auto", std::int64_t{spec.auto_warmup.active ? 1 : 0});
  if (spec.target.active()) row.target_error = target_text(spec.target.relative_error);
  row.max_measure_steps = spec.target.max_measure_steps;
  row.collision_precision =
      spec.record.collisions_in_double ? CollisionPrecision::full : CollisionPrecision::single;
  return row;
}

WindowVerdict window_verdict(Store& store, std::int64_t run, const RunSpec& spec) {
  WindowVerdict v;
  const StoredWindow stored = stored_window(store, run);
  v.measured_steps = stored.measured_steps;
  v.can_grow = stored.can_grow;
  const std::uint64_t minimum = spec.protocol.measure_steps;
  const std::string measured = "measured " + std::to_string(v.measured_steps) + " steps";
  if (!spec.target.active()) {
    v.satisfied = v.measured_steps >= minimum;
    v.reason =
        measured + (v.satisfied ? ", " : " of the ") + std::to_string(minimum) + " steps asked";
    return v;
  }
  if (v.measured_steps < minimum) {
    v.reason = measured + ", less than the minimum of " + std::to_string(minimum);
    return v;
  }
  const std::vector<TargetProgress> progress =
      target_progress(load_summary(store, run), spec.target.relative_error);
  v.satisfied = all_met(progress) || v.measured_steps >= spec.target.max_measure_steps;
  v.reason = measured + " (cap " + std::to_string(spec.target.max_measure_steps) +
             "): " + progress_text(progress);
  return v;
}

}  // namespace spinshear::runner
