// Resolving a run from the values a user gave: defaults, one form per quantity, the torque as
// τ̃/γ̇², windows in steps, the memory budget, the target of a window; and the canonical text of
// its identity.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "parameter_entries.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/run_memory.hpp"
#include "spinshear/schema/window_target.hpp"

namespace spinshear::schema {

namespace {

using entries::kMaxWindowSteps;

std::uint64_t window_steps(const ResolvedRun& run, bool warmup) {
  const engine::Scene& scene = run.spec.scene;
  const double strain = warmup ? run.warmup_strain : run.measure_strain;
  const double time = warmup ? run.warmup_time : run.measure_time;
  const std::string strain_name = warmup ? "warmup_strain" : "measure_strain";
  const std::string time_name = warmup ? "warmup_time" : "measure_time";
  double steps = 0;
  std::string key, given;
  if (time >= 0.0) {
    key = time_name;
    given = time_name + " = " + significant(time, 10);
    steps = time / scene.dt;
  } else {
    key = strain_name;
    if (!(scene.gamma_dot > 0.0))
      throw engine::SceneError(key, strain_name +
                                        " is given as a strain but gamma_dot = 0: give it as a "
                                        "time instead (" +
                                        time_name + ")");
    given = strain_name + " = " + significant(strain, 10);
    steps = strain / (scene.gamma_dot * scene.dt);
  }
  if (!(steps < kMaxWindowSteps))
    throw engine::SceneError(key, given + " is " + significant(steps, 3) +
                                      " steps of dt = " + significant(scene.dt, 10) +
                                      ": a window must fit in 2^62 (4.6e18) steps");
  // The same rounding as engine::steps_for, so the step counts (and run ids) do not change.
  return static_cast<std::uint64_t>(std::llround(steps));
}

// The cap of a targeted window in steps, and the checks between target, cap and minimum.
void resolve_target(ResolvedRun& run) {
  WindowTarget& target = run.spec.target;
  const bool capped = run.max_measure_strain >= 0.0;
  if (!target.active() && !capped) return;
  if (!target.active())
    throw engine::SceneError("max_measure_strain",
                             "max_measure_strain is the cap of an error-targeted window: give "
                             "target_error too (or leave the cap out for a fixed window)");
  if (!capped)
    throw engine::SceneError("target_error",
                             "target_error needs max_measure_strain, the cap of the window (a "
                             "run that never reaches its target must end)");
  const engine::Scene& scene = run.spec.scene;
  const std::string given = "max_measure_strain = " + significant(run.max_measure_strain, 10);
  if (!(scene.gamma_dot > 0.0))
    throw engine::SceneError("max_measure_strain",
                             given +
                                 " is a strain but gamma_dot = 0: an error-targeted window "
                                 "needs shear");
  const double steps = run.max_measure_strain / (scene.gamma_dot * scene.dt);
  if (!(steps < kMaxWindowSteps))
    throw engine::SceneError("max_measure_strain",
                             given + " is " + significant(steps, 3) +
                                 " steps of dt = " + significant(scene.dt, 10) +
                                 ": a window must fit in 2^62 (4.6e18) steps");
  target.max_measure_steps = static_cast<std::uint64_t>(std::llround(steps));
  if (target.max_measure_steps < run.spec.protocol.measure_steps)
    throw engine::SceneError("max_measure_strain",
                             given + " (" + std::to_string(target.max_measure_steps) +
                                 " steps) must be >= the minimum window, measure_strain (" +
                                 std::to_string(run.spec.protocol.measure_steps) + " steps)");
  if (target.relative_error.contains("g0") && !run.spec.record.pair_distribution)
    throw engine::SceneError("target_error",
                             "target_error names g0, which needs g(r): record.gr = true");
}

// warmup_strain = "auto": the cap in steps, and what it cannot be combined with.
void resolve_auto_warmup(ResolvedRun& run, bool cap_given) {
  if (!run.warmup_auto) {
    // At its default the cap changes nothing: a campaign may list every key at its default.
    if (cap_given && run.max_warmup_strain != kAutoMaxWarmupStrain)
      throw engine::SceneError("max_warmup_strain",
                               "max_warmup_strain is the cap of warmup_strain = \"auto\": give "
                               "warmup_strain = \"auto\" too, or leave the cap out");
    return;
  }
  const engine::Scene& scene = run.spec.scene;
  if (run.spec.target.active())
    throw engine::SceneError("warmup_strain",
                             "warmup_strain = \"auto\" tests fixed windows, one after the "
                             "other: it cannot be combined with target_error (give a warm-up "
                             "strain, or a fixed window)");
  const double cap = run.max_warmup_strain >= 0.0 ? run.max_warmup_strain : kAutoMaxWarmupStrain;
  const double steps = cap / (scene.gamma_dot * scene.dt);
  const std::string given = "max_warmup_strain = " + significant(cap, 10);
  if (!(steps < kMaxWindowSteps))
    throw engine::SceneError("max_warmup_strain",
                             given + " is " + significant(steps, 3) +
                                 " steps of dt = " + significant(scene.dt, 10) +
                                 ": a window must fit in 2^62 (4.6e18) steps");
  run.spec.auto_warmup.active = true;
  run.spec.auto_warmup.max_warmup_steps = static_cast<std::uint64_t>(std::llround(steps));
  if (run.spec.auto_warmup.max_warmup_steps < run.spec.protocol.warmup_steps)
    throw engine::SceneError("max_warmup_strain",
                             given +
                                 " must be >= the first window's warm-up of an auto warm-up, "
                                 "strain " +
                                 significant(kAutoFirstWarmupStrain, 10));
}

}  // namespace

ResolvedRun resolve(const GivenValues& given, const ResolveOptions& options) {
  for (const auto& [name, value] : given) {
    const Parameter* p = find_parameter(name);
    if (p == nullptr) throw std::logic_error("resolve: no parameter is named '" + name + "'");
    check_value(*p, value);
  }
  // One form per quantity: the second form given is the one named.
  std::map<std::string, std::vector<std::string>> forms;
  for (const auto& p : parameters())
    if (!p.group.empty() && given.contains(p.name)) forms[p.group].push_back(p.name);
  for (const auto& [group, names] : forms)
    if (names.size() > 1)
      throw engine::SceneError(
          names[1], "give " + group + " as " + names[0] + " or as " + names[1] + ", not both");

  // A parameter that gives others' values (a file with the box and the disks) excludes them.
  for (const auto& p : parameters()) {
    if (p.gives.empty() || !given.contains(p.name)) continue;
    std::vector<std::string> clash;
    for (const auto& other : p.gives)
      if (given.contains(other)) clash.push_back(other);
    if (clash.empty()) continue;
    std::string names;
    for (std::size_t i = 0; i < p.gives.size(); ++i)
      names += (i == 0 ? "" : i + 1 == p.gives.size() ? " and " : ", ") + p.gives[i];
    throw engine::SceneError(p.name, names + " come from the " + p.name +
                                         " file: leave them out (" + clash.front() +
                                         " is given too)");
  }

  // An imported file is read whole: its size is held to the memory limit before it is opened.
  if (auto it = given.find("initial"); it != given.end()) {
    const std::string& file = std::get<std::string>(it->second);
    std::error_code ec;
    const double bytes = static_cast<double>(std::filesystem::file_size(file, ec));
    const double limit =
        options.max_memory_bytes > 0.0 ? options.max_memory_bytes : machine_memory_bytes();
    if (!ec && limit > 0.0 && !(kBaseBytes + kImportBytesPerFileByte * bytes <= limit))
      throw engine::SceneError(
          "initial",
          "initial = '" + file + "' is " + memory_text(bytes) + ", and reading it needs about " +
              memory_text(kBaseBytes + kImportBytesPerFileByte * bytes) +
              " of memory: beyond the limit of " + memory_text(limit) +
              (options.max_memory_bytes > 0.0 ? " (--max-memory)" : " (the machine's memory)"));
  }

  ResolvedRun run;
  for (const bool last : {false, true}) {
    for (const auto& p : parameters()) {
      if (p.apply_last != last) continue;
      ParameterValue value = p.default_value;
      if (auto it = given.find(p.name); it != given.end())
        value = it->second;
      else if (!p.group.empty() && forms.contains(p.group))
        continue;  // another form of the quantity was given: this one takes no default
      if (!std::holds_alternative<std::monostate>(value)) p.apply(run, value);
    }
    if (last) break;
    // The torque given as τ̃/γ̇² is τ̃ before the parameters that depend on the others.
    if (run.tau_scaled) {
      engine::Scene& scene = run.spec.scene;
      if (!(scene.gamma_dot > 0.0))
        throw engine::SceneError("tau_scaled",
                                 "tau_scaled = tau/gamma_dot^2 needs gamma_dot > 0, got "
                                 "gamma_dot = " +
                                     significant(scene.gamma_dot, 10) +
                                     " (give the torque as tau instead)");
      // τ̃ = (τ̃/γ̇²) γ̇², rounded to 15 digits so the same torque given as tau is the same run.
      scene.tau = round_significant(*run.tau_scaled * scene.gamma_dot * scene.gamma_dot, 15);
    }
  }

  engine::Scene& scene = run.spec.scene;
  // Before the engine computes N as an integer (L = 1e308 would overflow it) and long before
  // anything is allocated.
  if (std::isfinite(scene.nu) && std::isfinite(scene.box) && scene.nu > 0.0 && scene.box > 0.0) {
    // N = ν L² / (π a²) must be a count of disks (< 2^62) before its memory means anything.
    const double largest_box =
        std::sqrt(0x1p62 * M_PI * scene.sizes.mean_square_radius() / scene.nu);
    if (!(scene.box < largest_box))
      throw engine::SceneError("box", "box must be " + find_parameter("box")->allowed() +
                                          " and < " + significant(largest_box, 4) +
                                          " at nu = " + significant(scene.nu, 6) +
                                          " (N = nu L^2 / pi < 2^62 disks), got " +
                                          significant(scene.box, 6) + ": the box is too large");
    const engine::MeasurementOptions& m = run.spec.measurement;
    const double gr_bins = std::min(m.gr_range, scene.box / 3.0) / m.gr_bin_width;
    const MemoryEstimate e = estimate_memory(run.spec);
    const double machine = machine_memory_bytes();
    const double limit = options.max_memory_bytes > 0.0 ? options.max_memory_bytes : machine;
    // Named after the input that needs the most: the box (or the file that gave it), or a bin
    // width.
    const std::string beyond =
        memory_text(e.bytes) + " of memory: beyond the limit of " + memory_text(limit) +
        (options.max_memory_bytes > 0.0
             ? " (--max-memory)"
             : " (the machine's memory, /proc/meminfo; --max-memory sets another)");
    if (limit > 0.0 && !(e.bytes <= limit)) {
      if (!(e.gr_bytes <= std::max(e.disk_bytes + e.area_bytes, e.profile_bytes)))
        throw engine::SceneError(
            "gr_bin_width",
            "gr_bin_width = " + significant(m.gr_bin_width, 6) +
                " over gr_range = " + significant(std::min(m.gr_range, scene.box / 3.0), 6) +
                " gives " + significant(gr_bins, 4) + " g(r) bins, an estimated " + beyond);
      if (!(e.profile_bytes <= e.disk_bytes + e.area_bytes))
        throw engine::SceneError("profile_bin_width",
                                 "profile_bin_width = " + significant(m.profile_bin_width, 6) +
                                     " across box = " + significant(scene.box, 6) + " gives " +
                                     significant(scene.box / m.profile_bin_width, 4) +
                                     " profile bins, an estimated " + beyond);
      throw engine::SceneError(
          run.spec.initial ? "initial" : "box",
          (run.spec.initial ? "initial = '" + run.spec.initial->file + "' gives box = "
                            : std::string("box = ")) +
              significant(scene.box, 6) + " at nu = " + significant(scene.nu, 6) +
              " gives N = " + significant(e.particles, 4) + " disks, an estimated " + beyond);
    }
    // Whatever the limit (none when the machine's memory cannot be read): a bin count must be
    // one the engine can allocate at all.
    if (!(gr_bins <= kMaxBins))
      throw engine::SceneError("gr_bin_width", "gr_bin_width = " + significant(m.gr_bin_width, 6) +
                                                   " gives " + significant(gr_bins, 4) +
                                                   " g(r) bins over gr_range: at most " +
                                                   significant(kMaxBins, 4) + " are allowed");
    if (!(scene.box / m.profile_bin_width <= kMaxBins))
      throw engine::SceneError("profile_bin_width",
                               "profile_bin_width = " + significant(m.profile_bin_width, 6) +
                                   " gives " + significant(scene.box / m.profile_bin_width, 4) +
                                   " profile bins across the box: at most " +
                                   significant(kMaxBins, 4) + " are allowed");
  }
  engine::validate(scene);
  if (run.warmup_auto && !(scene.gamma_dot > 0.0))  // before the strain is turned into steps
    throw engine::SceneError("warmup_strain",
                             "warmup_strain = \"auto\" extends the warm-up in strain: it needs "
                             "gamma_dot > 0 (give warmup_time instead)");
  run.spec.protocol.warmup_steps = window_steps(run, true);
  run.spec.protocol.measure_steps = window_steps(run, false);
  if (run.spec.protocol.measure_steps < run.spec.protocol.sample_interval)
    throw engine::SceneError(
        run.measure_time >= 0.0 ? "measure_time" : "measure_strain",
        std::string(run.measure_time >= 0.0 ? "measure_time" : "measure_strain") +
            ": the measurement window (" + std::to_string(run.spec.protocol.measure_steps) +
            " steps) must hold at least one sample (sample_interval " +
            std::to_string(run.spec.protocol.sample_interval) + " steps)");
  resolve_target(run);
  resolve_auto_warmup(run, given.contains("max_warmup_strain"));
  if (!run.spec.record.pair_distribution) run.spec.protocol.gr_interval = 0;
  validate(run.spec);
  return run;
}

std::string canonical_text(const RunSpec& spec, bool legacy) {
  std::map<std::string, std::string> lines;
  // An auto warm-up's chunk is the window: its length decides where the window starts.
  if (legacy || spec.auto_warmup.active)
    lines.emplace("measure_steps", std::to_string(spec.protocol.measure_steps));
  for (const auto& p : parameters()) {
    if (p.identity_key.empty()) continue;
    // Version 1 predates the collisions' books, and its runs had them: their line is version 2's.
    if (legacy && p.name == "record.collision_books") continue;
    std::optional<std::string> text = p.identity_text(spec);
    if (!text) continue;
    if (p.omit_at_default && std::holds_alternative<double>(p.default_value) &&
        *text == exact(std::get<double>(p.default_value)))
      continue;
    if (p.omit_at_default && std::holds_alternative<std::uint64_t>(p.default_value) &&
        *text == std::to_string(std::get<std::uint64_t>(p.default_value)))
      continue;
    lines.emplace(p.identity_key, *text);
  }
  std::string text;
  for (const auto& [key, value] : lines) text += key + "=" + value + "\n";
  return text;
}

}  // namespace spinshear::schema
