#include "spinshear/schema/window_target.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "spinshear/engine/scene.hpp"
#include "spinshear/schema/nearest_name.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::schema {

namespace {

std::string trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return "";
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

[[noreturn]] void refuse(const std::string& why) {
  throw engine::SceneError("target_error", "target_error" + why);
}

TargetProgress progress_of(const std::string& name, double target, const engine::BlockEstimate& e) {
  TargetProgress p;
  p.observable = name;
  p.target = target;
  p.converged = e.converged;
  p.error = e.samples > 0 && e.mean != 0.0 ? e.standard_error / std::abs(e.mean)
                                           : std::numeric_limits<double>::infinity();
  if (!std::isfinite(p.error)) p.error = std::numeric_limits<double>::infinity();
  return p;
}

}  // namespace

std::vector<std::string> target_observable_names() {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < engine::kObservableCount; ++k)
    names.emplace_back(engine::name(static_cast<engine::Observable>(k)));
  names.emplace_back("g0");
  return names;
}

std::string target_text(const TargetErrors& targets) {
  std::string text;
  for (const auto& [name, value] : targets)
    text += (text.empty() ? "" : ",") + name + "=" + shortest(value);
  return text;
}

TargetErrors parse_target_errors(std::string_view text) {
  const std::vector<std::string> names = target_observable_names();
  TargetErrors targets;
  if (trimmed(text).empty())
    refuse(" must name at least one observable, e.g. sigma_plus=0.02,Phi=0.03, got nothing");
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string_view::npos) comma = text.size();
    const std::string item = trimmed(text.substr(start, comma - start));
    start = comma + 1;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      refuse(" must be a list of observable=fraction, e.g. sigma_plus=0.02,Phi=0.03, got '" + item +
             "'");
    const std::string name = trimmed(std::string_view(item).substr(0, eq));
    const std::string value = trimmed(std::string_view(item).substr(eq + 1));
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      const std::string nearest = nearest_name(name, names);
      const std::string hint = nearest.empty() ? "" : " (did you mean " + nearest + "?)";
      refuse(" names '" + name + "', which is not an observable of the summaries" + hint +
             "; allowed: the observables of docs/schema.md's summaries table and g0");
    }
    double fraction = 0;
    const auto parsed = std::from_chars(value.data(), value.data() + value.size(), fraction);
    const bool number =
        parsed.ec == std::errc() && parsed.ptr == value.data() + value.size() && !value.empty();
    if (!number || !(fraction > 0.0 && fraction < 1.0))
      refuse("." + name + " must be a relative standard error in (0, 1), got '" + value + "'");
    if (!targets.emplace(name, fraction).second) refuse(" names " + name + " twice");
    if (comma == text.size()) break;
  }
  return targets;
}

std::vector<TargetProgress> target_progress(const engine::Measurement& measurement,
                                            const TargetErrors& targets) {
  std::vector<TargetProgress> progress;
  for (const auto& [name, target] : targets) {
    engine::BlockEstimate e;
    if (name == "g0") {
      e = measurement.contact.estimate(measurement.contact.choose().rung);
    } else {
      for (std::size_t k = 0; k < engine::kObservableCount; ++k)
        if (engine::name(static_cast<engine::Observable>(k)) == name)
          e = measurement.blocking[k].estimate();
    }
    progress.push_back(progress_of(name, target, e));
  }
  return progress;
}

std::vector<TargetProgress> target_progress(const engine::Summary& summary,
                                            const TargetErrors& targets) {
  std::vector<TargetProgress> progress;
  for (const auto& [name, target] : targets) {
    engine::BlockEstimate e = summary.g0;
    for (std::size_t k = 0; k < engine::kObservableCount; ++k)
      if (engine::name(static_cast<engine::Observable>(k)) == name) e = summary.observables[k];
    progress.push_back(progress_of(name, target, e));
  }
  return progress;
}

bool all_met(const std::vector<TargetProgress>& progress) {
  return std::all_of(progress.begin(), progress.end(),
                     [](const TargetProgress& p) { return p.met(); });
}

std::string progress_text(const std::vector<TargetProgress>& progress) {
  std::string text;
  for (const TargetProgress& p : progress) {
    text += (text.empty() ? "" : ", ") +
            fmt::format("{} {:.3g}/{:.3g}{}", p.observable, p.error, p.target,
                        p.met() ? " met" : (p.converged ? "" : " (not converged)"));
  }
  return text;
}

std::uint64_t target_chunk_steps(std::uint64_t minimum_steps, std::uint64_t sample_interval) {
  const std::uint64_t quarter = (minimum_steps + 3) / 4;
  const std::uint64_t samples =
      std::max<std::uint64_t>(1, (quarter + sample_interval - 1) / sample_interval);
  return samples * sample_interval;
}

std::uint64_t next_check_steps(std::uint64_t measured, std::uint64_t minimum_steps,
                               std::uint64_t maximum_steps, std::uint64_t sample_interval) {
  if (measured < minimum_steps) return minimum_steps;
  const std::uint64_t chunk = target_chunk_steps(minimum_steps, sample_interval);
  const std::uint64_t chunks = (measured - minimum_steps) / chunk + 1;
  if (chunks > (maximum_steps - minimum_steps) / chunk) return maximum_steps;
  return std::min(maximum_steps, minimum_steps + chunks * chunk);
}

}  // namespace spinshear::schema
