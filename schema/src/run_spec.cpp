#include "spinshear/schema/run_spec.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace spinshear::schema {

double RunSpec::tau_scaled() const {
  if (scene.gamma_dot <= 0.0) return std::numeric_limits<double>::quiet_NaN();
  return scene.tau / (scene.gamma_dot * scene.gamma_dot);
}

namespace {
std::string exact(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}
}  // namespace

std::string RunSpec::canonical() const {
  std::map<std::string, std::string> p;
  p["nu"] = exact(scene.nu);
  p["mu"] = exact(scene.mu);
  p["gamma_dot"] = exact(scene.gamma_dot);
  p["tau"] = exact(scene.tau);
  p["box"] = exact(scene.box);
  p["dt"] = exact(scene.dt);
  p["seed"] = std::to_string(scene.seed);
  p["friction"] = engine::to_string(scene.friction);
  p["velocity_noise"] = exact(scene.effective_velocity_noise());
  p["replica"] = std::to_string(replica);
  p["warmup_steps"] = std::to_string(protocol.warmup_steps);
  p["measure_steps"] = std::to_string(protocol.measure_steps);
  p["sample_interval"] = std::to_string(protocol.sample_interval);
  p["gr_interval"] = std::to_string(record.pair_distribution ? protocol.gr_interval : 0);
  p["overlap_limit"] = exact(protocol.overlap_limit);
  p["record_collisions"] = record.collisions ? "1" : "0";
  p["record_samples"] = record.samples ? "1" : "0";
  if (snapshot_every > 0) p["record_snapshots"] = std::to_string(snapshot_every);
  if (initial) p["initial"] = initial->hash;
  p["profile_bin_width"] = exact(measurement.profile_bin_width);
  if (record.pair_distribution) {
    p["gr_range"] = exact(measurement.gr_range);
    p["gr_bin_width"] = exact(measurement.gr_bin_width);
    p["g0_fit_width"] = exact(measurement.g0_fit_width);
  }
  std::string text;
  for (const auto& [key, value] : p) text += key + "=" + value + "\n";
  return text;
}

std::string RunSpec::id() const {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : canonical()) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

void validate(const RunSpec& spec) {
  engine::validate(spec.scene);
  if (spec.protocol.sample_interval == 0)
    throw engine::SceneError("sample_interval", "sample_interval must be >= 1 step");
  if (spec.protocol.measure_steps < spec.protocol.sample_interval)
    throw engine::SceneError("measure", "the measurement window (" + std::to_string(spec.protocol.measure_steps) +
                                            " steps) must hold at least one sample (sample_interval " +
                                            std::to_string(spec.protocol.sample_interval) + " steps)");
  if (!(spec.protocol.overlap_limit > 0.0 && spec.protocol.overlap_limit < 1.0))
    throw engine::SceneError("overlap_limit", "overlap_limit must be in (0, 1) [a]");
  if (spec.replica > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw engine::SceneError("replica", "replica must be < 2^63");
  const engine::MeasurementOptions& m = spec.measurement;
  if (!(m.profile_bin_width > 0.0 && m.profile_bin_width <= spec.scene.box))
    throw engine::SceneError("profile_bin_width", "profile_bin_width must be in (0, L] [a]");
  if (spec.record.pair_distribution) {
    if (!(m.gr_bin_width > 0.0 && m.gr_range > 2.0 * engine::kRadius + m.gr_bin_width))
      throw engine::SceneError("gr_bin_width", "g(r) needs gr_bin_width > 0 [a] and gr_range > 2a + gr_bin_width");
    if (!(m.g0_fit_width >= m.gr_bin_width && m.g0_fit_width < m.gr_range - 2.0 * engine::kRadius))
      throw engine::SceneError("g0_fit_width", "g0_fit_width must be in [gr_bin_width, gr_range - 2a) [a]");
  }
}

}  // namespace spinshear::schema
