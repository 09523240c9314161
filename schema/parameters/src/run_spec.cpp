#include "spinshear/schema/run_spec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <map>

#include "spinshear/schema/parameters.hpp"

namespace spinshear::schema {

double RunSpec::tau_scaled() const {
  if (scene.gamma_dot <= 0.0) return std::numeric_limits<double>::quiet_NaN();
  return scene.tau / (scene.gamma_dot * scene.gamma_dot);
}

std::string RunSpec::canonical() const {
  return canonical_text(*this);
}

std::string RunSpec::legacy_canonical() const {
  return canonical_text(*this, true);
}

std::string RunSpec::id() const {
  return identity_hash(canonical());
}

std::string RunSpec::legacy_id() const {
  return identity_hash(legacy_canonical());
}

std::optional<RunSpec> RunSpec::booked() const {
  if (!record.collisions || record.collision_books) return std::nullopt;
  RunSpec twin = *this;
  twin.record.collision_books = true;
  return twin;
}

std::string identity_hash(const std::string& canonical) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : canonical) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", hash);
}

namespace {

// A value in its own range, as the registry declares it (one message for every entry point).
void check(std::string_view name, const ParameterValue& value) {
  check_value(*find_parameter(name), value);
}

}  // namespace

void validate(const RunSpec& spec) {
  engine::validate(spec.scene);
  const engine::MeasurementOptions& m = spec.measurement;
  check("sample_interval", spec.protocol.sample_interval);
  check("overlap_limit", spec.protocol.overlap_limit);
  check("replica", spec.replica);
  check("profile_bin_width", m.profile_bin_width);
  if (spec.record.pair_distribution) {
    check("gr_bin_width", m.gr_bin_width);
    check("gr_range", m.gr_range);
    check("g0_fit_width", m.g0_fit_width);
  }
  // What one value allows another: the window holds a sample, the cap is at least the minimum,
  // the bins fit in the box and the fit in the range of g(r).
  if (spec.protocol.measure_steps < spec.protocol.sample_interval)
    throw engine::SceneError(
        "measure", "the measurement window (" + std::to_string(spec.protocol.measure_steps) +
                       " steps) must hold at least one sample (sample_interval " +
                       std::to_string(spec.protocol.sample_interval) + " steps)");
  if (spec.target.active() && spec.target.max_measure_steps < spec.protocol.measure_steps)
    throw engine::SceneError("max_measure_strain",
                             "max_measure_strain: the cap of the window (" +
                                 std::to_string(spec.target.max_measure_steps) +
                                 " steps) must be at least measure_strain, its minimum (" +
                                 std::to_string(spec.protocol.measure_steps) + " steps)");
  if (!(m.profile_bin_width <= spec.scene.box))
    throw engine::SceneError("profile_bin_width", "profile_bin_width must be in (0, L] [a]");
  if (spec.record.pair_distribution) {
    if (!(m.gr_range > 2.0 * engine::kRadius + m.gr_bin_width))
      throw engine::SceneError("gr_bin_width", "g(r) needs gr_range > 2a + gr_bin_width [a]");
    if (!(m.g0_fit_width >= m.gr_bin_width && m.g0_fit_width < m.gr_range - 2.0 * engine::kRadius))
      throw engine::SceneError("g0_fit_width",
                               "g0_fit_width must be in [gr_bin_width, gr_range - 2a) [a]");
  }
}

}  // namespace spinshear::schema
