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

std::string identity_hash(const std::string& canonical) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : canonical) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", hash);
}

void validate(const RunSpec& spec) {
  engine::validate(spec.scene);
  if (spec.protocol.sample_interval == 0)
    throw engine::SceneError("sample_interval", "sample_interval must be >= 1 step");
  if (spec.protocol.measure_steps < spec.protocol.sample_interval)
    throw engine::SceneError(
        "measure", "the measurement window (" + std::to_string(spec.protocol.measure_steps) +
                       " steps) must hold at least one sample (sample_interval " +
                       std::to_string(spec.protocol.sample_interval) + " steps)");
  if (!(spec.protocol.overlap_limit > 0.0 && spec.protocol.overlap_limit < 1.0))
    throw engine::SceneError("overlap_limit", "overlap_limit must be in (0, 1) [a]");
  if (spec.replica > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw engine::SceneError("replica", "replica must be < 2^63");
  if (spec.target.active() && spec.target.max_measure_steps < spec.protocol.measure_steps)
    throw engine::SceneError("max_measure_strain",
                             "max_measure_strain: the cap of the window (" +
                                 std::to_string(spec.target.max_measure_steps) +
                                 " steps) must be at least measure_strain, its minimum (" +
                                 std::to_string(spec.protocol.measure_steps) + " steps)");
  const engine::MeasurementOptions& m = spec.measurement;
  if (!(m.profile_bin_width > 0.0 && m.profile_bin_width <= spec.scene.box))
    throw engine::SceneError("profile_bin_width", "profile_bin_width must be in (0, L] [a]");
  if (spec.record.pair_distribution) {
    if (!(m.gr_bin_width > 0.0 && m.gr_range > 2.0 * engine::kRadius + m.gr_bin_width))
      throw engine::SceneError("gr_bin_width",
                               "g(r) needs gr_bin_width > 0 [a] and gr_range > 2a + gr_bin_width");
    if (!(m.g0_fit_width >= m.gr_bin_width && m.g0_fit_width < m.gr_range - 2.0 * engine::kRadius))
      throw engine::SceneError("g0_fit_width",
                               "g0_fit_width must be in [gr_bin_width, gr_range - 2a) [a]");
  }
}

}  // namespace spinshear::schema
