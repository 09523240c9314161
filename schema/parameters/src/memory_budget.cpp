// The memory a scene needs, estimated before anything is allocated, against the machine's
// (or a given) limit.
#include "spinshear/schema/memory_budget.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "spinshear/engine/scene.hpp"
#include "spinshear/schema/run_memory.hpp"

namespace spinshear::schema {

MemoryEstimate estimate_memory(double nu, double box, double profile_bin_width, double gr_bins,
                               double mean_square_radius) {
  MemoryEstimate e;
  e.particles = nu * box * box / (M_PI * mean_square_radius);
  const double bins = profile_bin_width > 0.0 ? box / profile_bin_width : 0.0;
  e.disk_bytes = kBytesPerDisk * e.particles;
  e.area_bytes = kBytesPerArea * box * box;
  e.profile_bytes = kBytesPerProfileBin * bins;
  e.gr_bytes = kBytesPerGrBin * gr_bins;
  e.bytes = kBaseBytes + e.disk_bytes + e.area_bytes + e.profile_bytes + e.gr_bytes;
  return e;
}

MemoryEstimate estimate_memory(const RunSpec& spec) {
  const engine::Scene& scene = spec.scene;
  const engine::MeasurementOptions& m = spec.measurement;
  // The bins the engine allocates: g(r) up to at most L/3 (engine::Measurement).
  const double gr_bins = std::min(m.gr_range, scene.box / 3.0) / m.gr_bin_width;
  MemoryEstimate e = estimate_memory(scene.nu, scene.box, m.profile_bin_width, gr_bins,
                                     scene.sizes.mean_square_radius());
  if (spec.record.collisions && !spec.record.collisions_in_double)
    e.bytes += kWrittenCollisionBytes;
  return e;
}

double machine_memory_bytes() {
  std::FILE* file = std::fopen("/proc/meminfo", "r");
  if (file == nullptr) return 0.0;
  double kilobytes = 0.0;
  char line[256];
  while (std::fgets(line, sizeof line, file) != nullptr)
    if (std::sscanf(line, "MemTotal: %lf kB", &kilobytes) == 1) break;
  std::fclose(file);
  return kilobytes * 1024.0;
}

double parse_memory_size(std::string_view text) {
  const auto refuse_size = [&text](const std::string& why) {
    throw engine::SceneError("max_memory",
                             "max_memory must be a size in bytes, > 0, with an "
                             "optional K, M, G or T (e.g. 64G), got '" +
                                 std::string(text) + "'" + why);
  };
  if (text.empty()) refuse_size(" (an empty value)");
  double factor = 1.0;
  std::string_view number = text;
  const char suffix = text.back();
  const std::string suffixes = "KMGT";
  if (const auto at = suffixes.find(suffix); at != std::string::npos) {
    factor = std::pow(1024.0, static_cast<double>(at + 1));
    number.remove_suffix(1);
  }
  double value = 0;
  const auto parsed = std::from_chars(number.data(), number.data() + number.size(), value);
  if (parsed.ec != std::errc() || parsed.ptr != number.data() + number.size() || number.empty())
    refuse_size("");
  if (!(std::isfinite(value) && value > 0.0)) refuse_size("");
  return value * factor;
}

}  // namespace spinshear::schema
