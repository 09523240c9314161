#pragma once
// The builders of the registry's entries, shared by the files that declare them (parameters.cpp,
// recording_parameters.cpp); internal to the registry.
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/parameters.hpp"

namespace spinshear::schema::entries {

inline double real(const ParameterValue& v) {
  return std::get<double>(v);
}
inline std::uint64_t count(const ParameterValue& v) {
  return std::get<std::uint64_t>(v);
}
inline bool flag(const ParameterValue& v) {
  return std::get<bool>(v);
}

inline std::optional<std::string> when_gr(const RunSpec& s, double value) {
  if (!s.record.pair_distribution) return std::nullopt;
  return exact(value);
}

inline std::uint64_t stored_gr_interval(const RunSpec& s) {
  return s.record.pair_distribution ? s.protocol.gr_interval : 0;
}

// A real parameter whose value sits in one field of the spec.
inline Parameter real_parameter(std::string name, std::string option, double default_value,
                                std::optional<Bound> lower, std::optional<Bound> upper,
                                std::string unit, std::string help) {
  Parameter p;
  p.name = std::move(name);
  p.option = std::move(option);
  p.type = ParameterType::real;
  p.default_value = default_value;
  p.lower = lower;
  p.upper = upper;
  p.unit = std::move(unit);
  p.help = std::move(help);
  return p;
}

inline Parameter count_parameter(std::string name, std::string option, std::uint64_t default_value,
                                 std::uint64_t minimum, std::string unit, std::string help) {
  Parameter p;
  p.name = std::move(name);
  p.option = std::move(option);
  p.type = ParameterType::count;
  p.default_value = default_value;
  p.lower = Bound{static_cast<double>(minimum), false};
  p.unit = std::move(unit);
  p.help = std::move(help);
  p.column_type = ColumnType::integer;
  return p;
}

inline Parameter flag_parameter(std::string name, bool default_value, std::string help) {
  Parameter p;
  p.name = std::move(name);
  p.option = "--record";
  p.type = ParameterType::flag;
  p.default_value = default_value;
  p.help = std::move(help);
  p.column_type = ColumnType::integer;
  return p;
}

// Identity, column and JSON of a field that is stored as it is given.
inline void stored_as(Parameter& p, const std::string& key,
                      std::function<double(const RunSpec&)> get, const std::string& json_key = "") {
  p.identity_key = key;
  p.identity_text = [get](const RunSpec& s) { return std::optional<std::string>(exact(get(s))); };
  p.column = key;
  p.column_type = ColumnType::real;
  p.json_key = json_key;
  p.stored = [get](const RunSpec& s) { return ParameterValue(get(s)); };
}

// 2^62: a window's step count must leave room for the sum of two windows in a signed INTEGER.
inline constexpr double kMaxWindowSteps = 4611686018427387904.0;

// An interval's value in steps: a count as it is, a strain converted like a window.
inline std::uint64_t interval_steps(const Parameter& p, const ParameterValue& v,
                                    const engine::Scene& scene) {
  if (std::holds_alternative<std::uint64_t>(v)) return std::get<std::uint64_t>(v);
  const double strain = std::get<double>(v);
  if (!(scene.gamma_dot > 0.0))
    throw engine::SceneError(p.name, p.name + " = " + significant(strain, 10) +
                                         " is a strain but gamma_dot = 0: give it as steps (an "
                                         "integer) instead");
  const double steps = strain / (scene.gamma_dot * scene.dt);
  if (!(steps < kMaxWindowSteps))
    throw engine::SceneError(p.name, p.name + " = " + significant(strain, 10) + " is " +
                                         significant(steps, 3) +
                                         " steps: an interval must fit in 2^62 (4.6e18) steps");
  const auto rounded = static_cast<std::uint64_t>(std::llround(steps));
  if (rounded == 0)
    throw engine::SceneError(p.name,
                             p.name + " = " + significant(strain, 10) +
                                 " is less than one step of dt = " + significant(scene.dt, 10));
  return rounded;
}

/// The entries of what is recorded, the measurement and the execution, after the scene's and the
/// protocol's (recording_parameters.cpp).
void add_recording_parameters(std::vector<Parameter>& r);

}  // namespace spinshear::schema::entries
