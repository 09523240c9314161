// The parameter registry. Adding a parameter is one entry below (restitution and threads are
// the examples of an identity parameter left out of the canonical text at its default, and of
// a parameter that is not identity at all). The option of simulate, the campaign key, the
// identity, the column and the JSON key follow; tests/runner/parameters_test.cpp then prints
// the new key table for docs/campaigns.md.
#include "spinshear/schema/parameters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <span>
#include <stdexcept>

#include "spinshear/schema/initial_state.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/window_target.hpp"

namespace spinshear::schema {

namespace {

// 17 significant digits: the canonical text must tell every double apart.
std::string exact(double value) {
  return fmt::format("{:.17g}", value);
}

std::string short_number(double value, int digits) {
  return fmt::format("{:.{}g}", value, digits);
}

double round_significant(double value, int digits) {
  if (value == 0.0 || !std::isfinite(value)) return value;
  return std::strtod(short_number(value, digits).c_str(), nullptr);
}

double real(const ParameterValue& v) {
  return std::get<double>(v);
}
std::uint64_t count(const ParameterValue& v) {
  return std::get<std::uint64_t>(v);
}
bool flag(const ParameterValue& v) {
  return std::get<bool>(v);
}

std::optional<std::string> when_gr(const RunSpec& s, double value) {
  if (!s.record.pair_distribution) return std::nullopt;
  return exact(value);
}

std::uint64_t stored_gr_interval(const RunSpec& s) {
  return s.record.pair_distribution ? s.protocol.gr_interval : 0;
}

// A real parameter whose value sits in one field of the spec.
Parameter real_parameter(std::string name, std::string option, double default_value,
                         std::optional<Bound> lower, std::optional<Bound> upper, std::string unit,
                         std::string help) {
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

Parameter count_parameter(std::string name, std::string option, std::uint64_t default_value,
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

Parameter flag_parameter(std::string name, bool default_value, std::string help) {
  Parameter p;
  p.name = std::move(name);
  p.option = "--record";
  p.type = ParameterType::flag;
  p.default_value = default_value;
  p.help = std::move(help);
  p.column_type = ColumnType::integer;
  return p;
}

// A real parameter whose range, default and unit the engine declares (engine::ParameterSpec):
// the registry states no range of its own.
std::optional<Bound> bound_of(const std::optional<engine::Bound>& b) {
  if (!b) return std::nullopt;
  return Bound{b->value, b->open};
}
Parameter declared_parameter(const engine::ParameterSpec& spec, std::string option,
                             std::string help) {
  return real_parameter(std::string(spec.name), std::move(option), spec.default_value,
                        bound_of(spec.lower), bound_of(spec.upper), std::string(spec.unit),
                        std::move(help));
}

// A choice among the engine's contact laws of one family (engine/contact_laws.hpp), the first
// the default: in the identity and the column only when it is not the default, so that runs
// stored before it keep their ids.
Parameter law_parameter(std::string name, std::string option,
                        std::span<const engine::LawDescription> laws, std::string column,
                        std::string engine::Scene::*field, std::string help) {
  Parameter p;
  p.name = name;
  p.option = std::move(option);
  p.type = ParameterType::choice;
  p.default_value = std::string(laws[0].name);
  for (const engine::LawDescription& law : laws) {
    p.choices.emplace_back(law.name);
    help += "; " + std::string(law.name) + ": " + std::string(law.help);
  }
  p.help = std::move(help);
  p.identity_key = name;
  p.omit_at_default = true;  // added after runs were stored: they keep their ids
  const std::string fallback(laws[0].name);
  p.identity_text = [field, fallback](const RunSpec& s) -> std::optional<std::string> {
    if (s.scene.*field == fallback) return std::nullopt;
    return s.scene.*field;
  };
  p.column = std::move(column);
  p.column_type = ColumnType::text;
  p.json_key = name;
  p.stored = [field](const RunSpec& s) { return ParameterValue(s.scene.*field); };
  p.apply = [field](ResolvedRun& run, const ParameterValue& v) {
    run.spec.scene.*field = std::get<std::string>(v);
  };
  return p;
}

// Identity, column and JSON of a field that is stored as it is given.
void stored_as(Parameter& p, const std::string& key, std::function<double(const RunSpec&)> get,
               const std::string& json_key = "") {
  p.identity_key = key;
  p.identity_text = [get](const RunSpec& s) { return std::optional<std::string>(exact(get(s))); };
  p.column = key;
  p.column_type = ColumnType::real;
  p.json_key = json_key;
  p.stored = [get](const RunSpec& s) { return ParameterValue(get(s)); };
}

// 2^62: a window's step count must leave room for the sum of two windows in a signed INTEGER.
constexpr double kMaxWindowSteps = 4611686018427387904.0;

// An interval's value in steps: a count as it is, a strain converted like a window.
std::uint64_t interval_steps(const Parameter& p, const ParameterValue& v,
                             const engine::Scene& scene) {
  if (std::holds_alternative<std::uint64_t>(v)) return std::get<std::uint64_t>(v);
  const double strain = std::get<double>(v);
  if (!(scene.gamma_dot > 0.0))
    throw engine::SceneError(p.name, p.name + " = " + short_number(strain, 10) +
                                         " is a strain but gamma_dot = 0: give it as steps (an "
                                         "integer) instead");
  const double steps = strain / (scene.gamma_dot * scene.dt);
  if (!(steps < kMaxWindowSteps))
    throw engine::SceneError(p.name, p.name + " = " + short_number(strain, 10) + " is " +
                                         short_number(steps, 3) +
                                         " steps: an interval must fit in 2^62 (4.6e18) steps");
  const auto rounded = static_cast<std::uint64_t>(std::llround(steps));
  if (rounded == 0)
    throw engine::SceneError(p.name,
                             p.name + " = " + short_number(strain, 10) +
                                 " is less than one step of dt = " + short_number(scene.dt, 10));
  return rounded;
}

std::vector<Parameter> make_registry() {
  std::vector<Parameter> r;
  const Bound zero_open{0.0, true}, zero_closed{0.0, false};

  // --- the scene (engine::Scene, physics.md §1) ---
  {
    Parameter p = declared_parameter(engine::scene_parameters::nu, "--nu",
                                     "area fraction ν (a warning above 0.85)");
    p.axis = true;
    stored_as(
        p, "nu", [](const RunSpec& s) { return s.scene.nu; }, "nu_requested");
    p.column = "nu_requested";
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.nu = real(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p = declared_parameter(engine::law_parameters::mu, "--mu",
                                     "friction coefficient μ (of the coulomb and spring laws)");
    p.axis = true;
    stored_as(
        p, "mu", [](const RunSpec& s) { return s.scene.mu; }, "mu");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.mu = real(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p = declared_parameter(engine::scene_parameters::gamma_dot, "--gamma-dot",
                                     "shear rate γ̇ (0: no shear, plain periodic box)");
    p.axis = true;
    stored_as(
        p, "gamma_dot", [](const RunSpec& s) { return s.scene.gamma_dot; }, "gamma_dot");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.gamma_dot = real(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p = declared_parameter(engine::scene_parameters::tau, "--tau",
                                     "external torque τ̃ (physics.md §4: τ̃ > 0 gives R < 0)");
    p.axis = true;
    p.group = "the torque";
    stored_as(
        p, "tau", [](const RunSpec& s) { return s.scene.tau; }, "tau");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.scene.tau = real(v);
      run.spec.torque_form = TorqueForm::tau;
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = real_parameter("tau_scaled", "--tau-scaled", 0.0, std::nullopt, std::nullopt, "",
                                 "the torque as τ̃/γ̇², the Bagnold-invariant form (needs γ̇ > 0)");
    p.default_value = std::monostate{};
    p.default_text = "—";
    p.axis = true;
    p.group = "the torque";
    // The identity holds τ̃ itself, whichever form gave it.
    p.identity_key = "tau";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(exact(s.scene.tau));
    };
    p.column = "tau_scaled";
    p.json_key = "tau_scaled";  // null when γ̇ = 0
    p.stored = [](const RunSpec& s) { return ParameterValue(s.tau_scaled()); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.tau_scaled = real(v);
      run.spec.torque_form = TorqueForm::tau_scaled;
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = declared_parameter(engine::scene_parameters::box, "--box",
                                     "box side L (N = ν L² / (π ⟨r²⟩) disks)");
    stored_as(
        p, "box", [](const RunSpec& s) { return s.scene.box; }, "box");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.box = real(v); };
    r.push_back(std::move(p));
  }
  {  // added after runs were stored: in the identity (its bytes' hash) only when given
    Parameter p;
    p.name = "initial";
    p.option = "--initial";
    p.type = ParameterType::path;
    p.default_value = std::monostate{};
    p.default_text = "— (placed disks)";
    p.help =
        "start from this LAMMPS data file of disks (atom_style sphere, diameters in [0.5, 8], "
        "square box, no tilt; docs/lammps-ovito.md): it gives box, nu and the sizes; the hash "
        "of its bytes, not its name, is part of the identity";
    p.gives = {"nu", "box", "size_distribution"};
    p.apply_last = true;  // read with the overlap limit; sets box and nu
    p.identity_key = "initial";
    p.omit_at_default = true;
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (!s.initial) return std::nullopt;
      return s.initial->hash;
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      const std::string& file = std::get<std::string>(v);
      std::shared_ptr<const InitialState> state;
      try {
        state = load_initial_state(file, run.spec.protocol.overlap_limit);
      } catch (const InterchangeError& e) {
        throw engine::SceneError("initial", "initial = '" + file + "': " + e.what());
      }
      start_from(run.spec, std::move(state));
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = declared_parameter(engine::scene_parameters::dt, "--dt", "time step Δt");
    stored_as(
        p, "dt", [](const RunSpec& s) { return s.scene.dt; }, "dt");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.dt = real(v); };
    r.push_back(std::move(p));
  }
  {  // identity, but left out of the canonical text at e = 1: stored runs keep their ids
    Parameter p = declared_parameter(engine::law_parameters::restitution, "--restitution",
                                     "normal restitution coefficient e of the normal law's "
                                     "dashpot (1: none)");
    stored_as(
        p, "restitution", [](const RunSpec& s) { return s.scene.restitution; }, "restitution");
    p.omit_at_default = true;
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.scene.restitution = real(v);
    };
    r.push_back(std::move(p));
  }
  {  // not identity: the results are bitwise the same for every thread count
    Parameter p =
        count_parameter("threads", "--threads", 1, 1, "",
                        "threads of the run's engine, the least a run gets: spinshear run "
                        "gives each run its share of the free cores (results "
                        "identical for any count)");
    p.upper = Bound{256.0, false};
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.numerical.threads = static_cast<unsigned>(count(v));
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p;
    p.name = "friction";
    p.option = "--friction";
    p.type = ParameterType::choice;
    p.default_value = std::string("capped");
    p.choices = {"capped", "sign"};
    p.help = "friction rule of physics.md §2: the consistent discretisation, or the raw sign law";
    p.identity_key = "friction";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(engine::to_string(s.scene.friction));
    };
    p.column = "friction_rule";
    p.column_type = ColumnType::text;
    p.json_key = "friction";
    p.stored = [](const RunSpec& s) { return ParameterValue(engine::to_string(s.scene.friction)); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.scene.friction = engine::friction_rule_from_string(std::get<std::string>(v));
    };
    r.push_back(std::move(p));
  }
  // --- the contact laws and the disk sizes (physics.md §12), declared by the engine ---
  r.push_back(law_parameter("normal", "--normal", engine::normal_laws(), "normal_law",
                            &engine::Scene::normal, "normal contact law"));
  r.push_back(law_parameter("tangential", "--tangential", engine::tangential_laws(),
                            "tangential_law", &engine::Scene::tangential,
                            "tangential contact law (μ = 0: none)"));
  {  // in the identity only with the spring, the law it belongs to
    Parameter p =
        declared_parameter(engine::law_parameters::tangential_stiffness, "--tangential-stiffness",
                           "κ_t/κ_n of the tangential spring (tangential = spring)");
    p.identity_key = p.column = p.json_key = "tangential_stiffness";
    p.omit_at_default = true;  // and only with the spring: stored runs keep their ids
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (s.scene.tangential != "spring") return std::nullopt;
      return exact(s.scene.tangential_stiffness);
    };
    // NULL in the column and null in the JSON without the spring.
    p.stored = [](const RunSpec& s) {
      return ParameterValue(s.scene.tangential == "spring"
                                ? s.scene.tangential_stiffness
                                : std::numeric_limits<double>::quiet_NaN());
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.scene.tangential_stiffness = real(v);
    };
    r.push_back(std::move(p));
  }
  {  // in the identity only when not monodisperse: stored runs keep their ids
    Parameter p;
    p.name = "size_distribution";
    p.option = "--size-distribution";
    p.type = ParameterType::table;
    p.default_value = std::string("monodisperse");
    p.default_text = "monodisperse (every radius a)";
    p.help =
        "disk sizes (physics.md §12): { kind = \"bidisperse\", ratio = r_big/r_small, "
        "fraction = of small disks } (the small radius a), { kind = \"uniform\", min, max } "
        "[a], { kind = \"lognormal\", sigma } (mean radius a); simulate: "
        "bidisperse,ratio=1.4,fraction=0.5";
    p.identity_key = p.column = p.json_key = "size_distribution";
    p.omit_at_default = true;
    p.column_type = ColumnType::text;
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (s.scene.sizes.monodisperse()) return std::nullopt;
      return engine::to_string(s.scene.sizes);
    };
    p.stored = [](const RunSpec& s) { return ParameterValue(engine::to_string(s.scene.sizes)); };
    p.check_text = [](const std::string& text) { engine::size_distribution_from_string(text); };
    namespace sizes = engine::size_parameters;  // the ranges the engine declares
    p.table_allowed = "kind = monodisperse, bidisperse (ratio " + sizes::ratio.allowed() +
                      ", fraction " + sizes::fraction.allowed() + "), uniform (min and max " +
                      sizes::min.allowed() + ", min < max) or lognormal (sigma " +
                      sizes::sigma.allowed() + ")";
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.scene.sizes = engine::size_distribution_from_string(std::get<std::string>(v));
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p =
        declared_parameter(engine::scene_parameters::velocity_noise, "--velocity-noise",
                           "standard deviation of each initial peculiar velocity component");
    p.default_value = std::monostate{};
    p.default_text = "a·γ̇ (0.01 unsheared)";
    stored_as(p, "velocity_noise",
              [](const RunSpec& s) { return s.scene.effective_velocity_noise(); });
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.scene.velocity_noise = real(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = count_parameter("seed", "--seed", 1, 0, "",
                                  "random seed (a campaign derives it from [campaign] seed and "
                                  "the replica)");
    p.scope = ParameterScope::command_line;
    p.identity_key = "seed";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(std::to_string(s.scene.seed));
    };
    p.column = "seed";
    p.column_type = ColumnType::text;  // decimal: SQLite's INTEGER is signed
    p.json_key = "seed";
    p.stored = [](const RunSpec& s) { return ParameterValue(s.scene.seed); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.seed = count(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p = count_parameter("replica", "--replica", 0, 0, "",
                                  "replica number (a campaign numbers its replicas 0, 1, ...)");
    p.upper = Bound{9223372036854775808.0, true};  // < 2^63: a signed INTEGER in the store
    p.scope = ParameterScope::command_line;
    p.identity_key = "replica";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(std::to_string(s.replica));
    };
    p.column = "replica";
    p.stored = [](const RunSpec& s) { return ParameterValue(s.replica); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.replica = count(v); };
    r.push_back(std::move(p));
  }

  // --- the protocol: windows and sampling (engine::RunProtocol) ---
  auto window = [&r](std::string name, std::string option, double default_value, bool strain,
                     bool warmup) {
    Parameter p = real_parameter(std::move(name), std::move(option), default_value,
                                 Bound{0.0, !warmup}, std::nullopt, strain ? "" : "t_col",
                                 std::string(warmup ? "warm-up" : "measurement") + " window as " +
                                     (strain ? "a strain γ̇ t (needs γ̇ > 0)" : "a time"));
    if (!strain) p.default_value = std::monostate{};
    if (!strain) p.default_text = "—";
    p.group = warmup ? "the warm-up window" : "the measurement window";
    const std::string key = warmup ? "warmup_steps" : "measure_steps";
    // The warm-up makes the state the window starts from: physics. The window's length is not:
    // a longer window is the same run grown (canonical_text adds it for identity version 1).
    if (warmup) {
      p.identity_key = key;
      p.identity_text = [](const RunSpec& s) {
        return std::optional<std::string>(std::to_string(s.protocol.warmup_steps));
      };
    }
    p.column = key;
    p.column_type = ColumnType::integer;
    p.stored = [warmup](const RunSpec& s) {
      return ParameterValue(warmup ? s.protocol.warmup_steps : s.protocol.measure_steps);
    };
    double ResolvedRun::*field =
        warmup ? (strain ? &ResolvedRun::warmup_strain : &ResolvedRun::warmup_time)
               : (strain ? &ResolvedRun::measure_strain : &ResolvedRun::measure_time);
    p.apply = [field](ResolvedRun& run, const ParameterValue& v) { run.*field = real(v); };
    r.push_back(std::move(p));
  };
  window("warmup_strain", "--warmup-strain", 2.0, true, true);
  window("warmup_time", "--warmup-time", 0.0, false, true);
  window("measure_strain", "--measure-strain", 5.0, true, false);
  window("measure_time", "--measure-time", 0.0, false, false);
  {  // error-targeted windows (schema/window_target.hpp): not identity, like the window
    Parameter p = real_parameter("max_measure_strain", "--max-measure-strain", 0.0, zero_open,
                                 std::nullopt, "",
                                 "cap of an error-targeted window as a strain (needs target_error; "
                                 "measure_strain is then the minimum)");
    p.default_value = std::monostate{};
    p.default_text = "— (no cap: a fixed window)";
    p.column = "max_measure_steps";
    p.column_type = ColumnType::integer;
    p.json_key = "max_measure_steps";
    p.stored = [](const RunSpec& s) {
      return s.target.active() ? ParameterValue(s.target.max_measure_steps) : ParameterValue();
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.max_measure_strain = real(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p;
    p.name = "target_error";
    p.option = "--target-error";
    p.type = ParameterType::fractions;
    p.default_value = std::monostate{};
    p.default_text = "— (a fixed window)";
    p.help =
        "stop the window at the first chunk where every named observable's block average has "
        "at most this relative standard error, e.g. { sigma_plus = 0.02, Phi = 0.03 } "
        "(simulate: sigma_plus=0.02,Phi=0.03; needs max_measure_strain)";
    p.column = "target_error";
    p.column_type = ColumnType::text;
    p.json_key = "target_error";
    p.stored = [](const RunSpec& s) {
      return s.target.active() ? ParameterValue(target_text(s.target.relative_error))
                               : ParameterValue();
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.target.relative_error = parse_target_errors(std::get<std::string>(v));
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = count_parameter("sample_interval", "--sample-interval", 50, 1, "steps",
                                  "steps between samples of the observables");
    p.aliases = {"--sample-every"};
    p.identity_key = p.column = "sample_interval";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(std::to_string(s.protocol.sample_interval));
    };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.protocol.sample_interval); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.protocol.sample_interval = count(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = count_parameter("gr_interval", "--gr-interval", 10, 1, "samples",
                                  "samples between g(r) evaluations");
    p.identity_key = p.column = "gr_interval";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(std::to_string(stored_gr_interval(s)));
    };
    p.stored = [](const RunSpec& s) { return ParameterValue(stored_gr_interval(s)); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.protocol.gr_interval = count(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p =
        real_parameter("overlap_limit", "--overlap-limit", 0.25, zero_open, Bound{1.0, true}, "a",
                       "a larger overlap stops the run as unstable (Δt or γ̇ too large)");
    stored_as(p, "overlap_limit", [](const RunSpec& s) { return s.protocol.overlap_limit; });
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.protocol.overlap_limit = real(v);
    };
    r.push_back(std::move(p));
  }

  // --- what is recorded (Recording) ---
  {
    Parameter p =
        flag_parameter("record.collisions", false,
                       "store every collision of the window (physics.md §7; needs a store)");
    p.identity_key = p.column = "record_collisions";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(s.record.collisions ? "1" : "0");
    };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.record.collisions); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.record.collisions = flag(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p =
        flag_parameter("record.samples", false, "store the samples' time series (needs a store)");
    p.identity_key = p.column = "record_samples";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(s.record.samples ? "1" : "0");
    };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.record.samples); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.record.samples = flag(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p = flag_parameter("record.gr", true, "compute and store g(r) (needed for g0)");
    // Recorded or not shows in gr_interval (0: no g(r)).
    p.identity_key = "gr_interval";
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(std::to_string(stored_gr_interval(s)));
    };
    p.column = "record_gr";
    p.stored = [](const RunSpec& s) {
      return ParameterValue(s.record.pair_distribution && s.protocol.gr_interval > 0);
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.record.pair_distribution = flag(v);
    };
    r.push_back(std::move(p));
  }

  {  // added after runs were stored: in the identity only when frames are asked for
    Parameter p;
    p.name = "record.snapshots";
    p.option = "--snapshot-every";
    p.type = ParameterType::interval;
    p.default_value = std::monostate{};
    p.default_text = "— (the final state only)";
    p.lower = Bound{1.0, false};
    p.unit = "steps";
    p.help =
        "a frame of the state every this many steps, or this strain (a float; the final state "
        "is always kept; spinshear export writes them; simulate: with --record snapshots)";
    p.needs_store = true;
    p.apply_last = true;  // a strain needs γ̇ and Δt
    p.identity_key = "record_snapshots";
    p.omit_at_default = true;
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (s.snapshot_every == 0) return std::nullopt;
      return std::to_string(s.snapshot_every);
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.snapshot_every =
          interval_steps(*find_parameter("record.snapshots"), v, run.spec.scene);
    };
    r.push_back(std::move(p));
  }

  // --- the measurement (engine::MeasurementOptions, physics.md §6) ---
  {
    Parameter p =
        real_parameter("gr_range", "--gr-range", 4.0, Bound{2.0, true}, std::nullopt, "a",
                       "g(r) up to this distance (> 2 + gr_bin_width; at most L/3 is used)");
    p.identity_key = p.column = "gr_range";
    p.identity_text = [](const RunSpec& s) { return when_gr(s, s.measurement.gr_range); };
    // The range the measurement really uses: at most L/3 (engine::Measurement).
    p.stored = [](const RunSpec& s) {
      return ParameterValue(std::min(s.measurement.gr_range,
                                     s.scene.box / (3.0 * s.scene.max_radius()) * (1.0 - 1e-9)));
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.gr_range = real(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = real_parameter("gr_bin_width", "--gr-bin-width", 0.01, zero_open, std::nullopt,
                                 "a", "bin width of g(r)");
    p.identity_key = p.column = "gr_bin_width";
    p.identity_text = [](const RunSpec& s) { return when_gr(s, s.measurement.gr_bin_width); };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.measurement.gr_bin_width); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.gr_bin_width = real(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p =
        real_parameter("g0_fit_width", "--g0-fit-width", 0.1, zero_open, std::nullopt, "a",
                       "w: g0 from a linear fit over [2a, 2a + w], w in [gr_bin_width, "
                       "gr_range - 2) (physics.md §6)");
    p.identity_key = p.column = "g0_fit_width";
    p.identity_text = [](const RunSpec& s) { return when_gr(s, s.measurement.g0_fit_width); };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.measurement.g0_fit_width); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.g0_fit_width = real(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = real_parameter("profile_bin_width", "--profile-bin-width", 5.0, zero_open,
                                 std::nullopt, "a", "bin width of the profiles across y (<= box)");
    stored_as(p, "profile_bin_width",
              [](const RunSpec& s) { return s.measurement.profile_bin_width; });
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.profile_bin_width = real(v);
    };
    r.push_back(std::move(p));
  }

  // --- execution: not part of the identity (checkpoints are exact) ---
  {
    Parameter p =
        count_parameter("checkpoint_every", "--checkpoint-every", 0, 0, "steps",
                        "checkpoint at least every this many steps (0: by wall clock only)");
    p.needs_store = true;
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.checkpoint_every_steps = count(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = real_parameter("checkpoint_seconds", "--checkpoint-seconds", 600.0, zero_closed,
                                 std::nullopt, "s",
                                 "checkpoint at least every this many seconds of wall clock (0: "
                                 "by step count only)");
    p.needs_store = true;
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.checkpoint_seconds = real(v); };
    r.push_back(std::move(p));
  }
  return r;
}

std::string type_word(ParameterType type) {
  switch (type) {
    case ParameterType::real:
      return "a number";
    case ParameterType::count:
      return "an integer";
    case ParameterType::flag:
      return "true or false";
    case ParameterType::choice:
      return "a string";
    case ParameterType::interval:
      return "an integer or a number";
    case ParameterType::path:
      return "a file name";
    case ParameterType::fractions:
      return "a table of observable = fraction";
    case ParameterType::table:
      return "a table";
  }
  return "";
}

[[noreturn]] void refuse(const Parameter& p, const std::string& got) {
  throw engine::SceneError(p.name, p.name + " must be " + p.allowed() + ", got " + got);
}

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
    given = time_name + " = " + short_number(time, 10);
    steps = time / scene.dt;
  } else {
    key = strain_name;
    if (!(scene.gamma_dot > 0.0))
      throw engine::SceneError(key, strain_name +
                                        " is given as a strain but gamma_dot = 0: give it as a "
                                        "time instead (" +
                                        time_name + ")");
    given = strain_name + " = " + short_number(strain, 10);
    steps = strain / (scene.gamma_dot * scene.dt);
  }
  if (!(steps < kMaxWindowSteps))
    throw engine::SceneError(key, given + " is " + short_number(steps, 3) +
                                      " steps of dt = " + short_number(scene.dt, 10) +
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
  const std::string given = "max_measure_strain = " + short_number(run.max_measure_strain, 10);
  if (!(scene.gamma_dot > 0.0))
    throw engine::SceneError("max_measure_strain",
                             given +
                                 " is a strain but gamma_dot = 0: an error-targeted window "
                                 "needs shear");
  const double steps = run.max_measure_strain / (scene.gamma_dot * scene.dt);
  if (!(steps < kMaxWindowSteps))
    throw engine::SceneError("max_measure_strain",
                             given + " is " + short_number(steps, 3) +
                                 " steps of dt = " + short_number(scene.dt, 10) +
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

}  // namespace

std::string Parameter::allowed() const {
  const std::string unit_text = unit.empty() ? "" : " [" + unit + "]";
  switch (type) {
    case ParameterType::flag:
      return "true or false";
    case ParameterType::choice: {
      std::string text;
      for (std::size_t i = 0; i < choices.size(); ++i)
        text += (i == 0 ? "'" : i + 1 == choices.size() ? " or '" : ", '") + choices[i] + "'";
      return text;
    }
    case ParameterType::count: {
      std::string text = "an integer >= " + short_number(lower ? lower->value : 0.0, 20);
      if (upper && upper->value >= 9223372036854775808.0)
        text += " and < 2^63";
      else if (upper)
        text += (upper->open ? " and < " : " and <= ") + short_number(upper->value, 20);
      return text + unit_text;
    }
    case ParameterType::interval:
      return "an integer >= " + short_number(lower ? lower->value : 0.0, 20) + unit_text +
             ", or a strain > 0 (a number with a fraction, needs γ̇ > 0)";
    case ParameterType::path:
      return "a file (in a campaign, relative to the campaign file)";
    case ParameterType::fractions:
      return "observable = relative standard error in (0, 1), for observables of the summaries";
    case ParameterType::table:
      return table_allowed;
    case ParameterType::real:
      break;
  }
  auto show = [](double v) { return short_number(v, 5); };
  std::string text;
  if (lower && upper)
    text = "in " + std::string(lower->open ? "(" : "[") + show(lower->value) + ", " +
           show(upper->value) + (upper->open ? ")" : "]");
  else if (lower)
    text = (lower->open ? "> " : ">= ") + show(lower->value);
  else if (upper)
    text = (upper->open ? "< " : "<= ") + show(upper->value);
  else
    text = "a finite number";
  return text + unit_text;
}

std::string Parameter::default_description() const {
  if (!default_text.empty()) return default_text;
  return to_text(default_value);
}

std::string to_text(const ParameterValue& value) {
  if (std::holds_alternative<double>(value)) return short_number(std::get<double>(value), 10);
  if (std::holds_alternative<std::uint64_t>(value))
    return std::to_string(std::get<std::uint64_t>(value));
  if (std::holds_alternative<bool>(value)) return std::get<bool>(value) ? "true" : "false";
  if (std::holds_alternative<std::string>(value)) return "'" + std::get<std::string>(value) + "'";
  return "nothing";
}

const std::vector<Parameter>& parameters() {
  static const std::vector<Parameter> registry = make_registry();
  return registry;
}

const Parameter* find_parameter(std::string_view name) {
  for (const auto& p : parameters())
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> parameter_names() {
  std::vector<std::string> names;
  for (const auto& p : parameters()) names.push_back(p.name);
  return names;
}

ParameterValue parse_value(const Parameter& p, std::string_view text) {
  const auto refuse_text = [&p](const std::string& why) { refuse(p, why); };
  if (text.empty()) refuse_text("an empty value");
  const std::string quoted = "'" + std::string(text) + "'";
  // A leading '+' as TOML allows it ("+5"); from_chars reads none.
  if (text.size() > 1 && text.front() == '+' && text[1] != '-' && text[1] != '+')
    text.remove_prefix(1);
  switch (p.type) {
    case ParameterType::real: {
      double value = 0;
      const char* end = text.data() + text.size();
      // from_chars reads no hexadecimal without chars_format::hex, no leading '+' and no
      // spaces: "0x10" stops after the "0" and is refused below.
      const auto parsed = std::from_chars(text.data(), end, value);
      if (parsed.ec == std::errc::result_out_of_range)
        refuse_text(quoted + " (too large or too small for a double)");
      if (parsed.ec != std::errc() || parsed.ptr != end) refuse_text(quoted + " (not a number)");
      return value;
    }
    case ParameterType::count: {
      if (text.front() == '-') refuse_text(quoted + " (negative)");
      std::uint64_t value = 0;
      const char* end = text.data() + text.size();
      const auto parsed = std::from_chars(text.data(), end, value);
      if (parsed.ec == std::errc::result_out_of_range) refuse_text(quoted + " (beyond 2^64 - 1)");
      if (parsed.ec != std::errc() || parsed.ptr != end)
        refuse_text(quoted + " (not a plain decimal integer)");
      return value;
    }
    case ParameterType::flag:
      if (text == "true" || text == "1") return true;
      if (text == "false" || text == "0") return false;
      refuse(p, quoted);
    case ParameterType::choice:
    case ParameterType::path:
    case ParameterType::fractions:
    case ParameterType::table:
      return std::string(text);
    case ParameterType::interval: {
      // Digits only: steps; anything else a number must be: a strain.
      if (text.find_first_not_of("0123456789") == std::string_view::npos) {
        std::uint64_t value = 0;
        const auto parsed = std::from_chars(text.data(), text.data() + text.size(), value);
        if (parsed.ec == std::errc::result_out_of_range) refuse_text(quoted + " (beyond 2^64 - 1)");
        return value;
      }
      double value = 0;
      const char* end = text.data() + text.size();
      const auto parsed = std::from_chars(text.data(), end, value);
      if (parsed.ec == std::errc::result_out_of_range)
        refuse_text(quoted + " (too large or too small for a double)");
      if (parsed.ec != std::errc() || parsed.ptr != end) refuse_text(quoted + " (not a number)");
      return value;
    }
  }
  return std::monostate{};
}

void check_value(const Parameter& p, const ParameterValue& value) {
  switch (p.type) {
    case ParameterType::real: {
      if (!std::holds_alternative<double>(value))
        throw engine::SceneError(p.name, p.name + " must be " + type_word(p.type) + " (" +
                                             p.allowed() + "), got " + to_text(value));
      const double v = std::get<double>(value);
      bool ok = std::isfinite(v);
      if (p.lower) ok = ok && (p.lower->open ? v > p.lower->value : v >= p.lower->value);
      if (p.upper) ok = ok && (p.upper->open ? v < p.upper->value : v <= p.upper->value);
      if (!ok) refuse(p, to_text(value));
      return;
    }
    case ParameterType::count: {
      if (!std::holds_alternative<std::uint64_t>(value))
        throw engine::SceneError(p.name,
                                 p.name + " must be " + p.allowed() + ", got " + to_text(value));
      const auto v = static_cast<double>(std::get<std::uint64_t>(value));
      bool ok = !p.lower || v >= p.lower->value;
      if (p.upper) ok = ok && v < p.upper->value;
      if (!ok) refuse(p, to_text(value));
      return;
    }
    case ParameterType::flag:
      if (!std::holds_alternative<bool>(value)) refuse(p, to_text(value));
      return;
    case ParameterType::interval: {
      if (std::holds_alternative<std::uint64_t>(value)) {
        if (p.lower && static_cast<double>(std::get<std::uint64_t>(value)) < p.lower->value)
          refuse(p, to_text(value));
        return;
      }
      if (!std::holds_alternative<double>(value)) refuse(p, to_text(value));
      const double v = std::get<double>(value);
      if (!(std::isfinite(v) && v > 0.0)) refuse(p, to_text(value));
      return;
    }
    case ParameterType::path:
      if (!std::holds_alternative<std::string>(value) || std::get<std::string>(value).empty())
        refuse(p, to_text(value));
      return;
    case ParameterType::fractions:
      if (!std::holds_alternative<std::string>(value)) refuse(p, to_text(value));
      parse_target_errors(std::get<std::string>(value));  // throws naming the entry
      return;
    case ParameterType::table:
      if (!std::holds_alternative<std::string>(value)) refuse(p, to_text(value));
      p.check_text(std::get<std::string>(value));  // throws naming the key
      return;
    case ParameterType::choice:
      if (!std::holds_alternative<std::string>(value) ||
          std::find(p.choices.begin(), p.choices.end(), std::get<std::string>(value)) ==
              p.choices.end())
        refuse(p, to_text(value));
      return;
  }
}

std::vector<engine::SceneError> check_values(const GivenValues& given) {
  std::vector<engine::SceneError> errors;
  for (const auto& [name, value] : given) {
    const Parameter* p = find_parameter(name);
    if (p == nullptr) throw std::logic_error("check_values: no parameter is named '" + name + "'");
    try {
      check_value(*p, value);
    } catch (const engine::SceneError& e) {
      errors.push_back(e);
    }
  }
  return errors;
}

MemoryEstimate estimate_memory(double nu, double box, double profile_bin_width,
                               double mean_square_radius) {
  MemoryEstimate e;
  e.particles = nu * box * box / (M_PI * mean_square_radius);
  const double bins = profile_bin_width > 0.0 ? box / profile_bin_width : 0.0;
  e.bytes = kBaseBytes + kBytesPerDisk * e.particles + kBytesPerArea * box * box +
            kBytesPerProfileBin * bins;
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

std::string memory_text(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int unit = 0;
  while (unit < 6 && bytes >= 1024.0) {
    bytes /= 1024.0;
    ++unit;
  }
  if (!std::isfinite(bytes)) return "inf B";
  return short_number(bytes, 3) + " " + units[unit];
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
                                     short_number(scene.gamma_dot, 10) +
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
                                          " and < " + short_number(largest_box, 4) +
                                          " at nu = " + short_number(scene.nu, 6) +
                                          " (N = nu L^2 / pi < 2^62 disks), got " +
                                          short_number(scene.box, 6) + ": the box is too large");
    const MemoryEstimate e =
        estimate_memory(scene.nu, scene.box, run.spec.measurement.profile_bin_width,
                        scene.sizes.mean_square_radius());
    const double machine = machine_memory_bytes();
    const double limit = options.max_memory_bytes > 0.0 ? options.max_memory_bytes : machine;
    if (limit > 0.0 && !(e.bytes <= limit))
      throw engine::SceneError(
          "box", "box = " + short_number(scene.box, 6) + " at nu = " + short_number(scene.nu, 6) +
                     " gives N = " + short_number(e.particles, 4) + " disks, an estimated " +
                     memory_text(e.bytes) + " of memory: beyond the limit of " +
                     memory_text(limit) +
                     (options.max_memory_bytes > 0.0
                          ? " (--max-memory)"
                          : " (the machine's memory, /proc/meminfo; --max-memory sets another)"));
  }
  engine::validate(scene);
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
  if (!run.spec.record.pair_distribution) run.spec.protocol.gr_interval = 0;
  validate(run.spec);
  return run;
}

std::string canonical_text(const RunSpec& spec, bool legacy) {
  std::map<std::string, std::string> lines;
  if (legacy) lines.emplace("measure_steps", std::to_string(spec.protocol.measure_steps));
  for (const auto& p : parameters()) {
    if (p.identity_key.empty()) continue;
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

std::string parameter_table_markdown() {
  auto escape = [](std::string text) {
    for (std::size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2))
      text.replace(at, 1, "\\|");
    return text;
  };
  std::string table =
      "| key | option of `simulate` | type | default | allowed | identity | meaning |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const auto& p : parameters()) {
    const bool campaign = p.scope == ParameterScope::everywhere;
    std::string option = "`" + p.option + "`";
    for (const auto& alias : p.aliases) option += " (or `" + alias + "`)";
    const char* type = p.type == ParameterType::real        ? "number"
                       : p.type == ParameterType::count     ? "integer"
                       : p.type == ParameterType::flag      ? "boolean"
                       : p.type == ParameterType::interval  ? "integer or number"
                       : p.type == ParameterType::fractions ? "table"
                       : p.type == ParameterType::table     ? "table"
                                                            : "string";
    table += "| " + (campaign ? "`" + p.name + "`" : "— (`" + p.name + "`)") + " | " + option +
             " | " + type + " | " + escape(p.default_description()) + " | " + escape(p.allowed()) +
             " | " + (p.identity_key.empty() ? "no" : "yes") + " | " + escape(p.help) + " |\n";
  }
  return table;
}

}  // namespace spinshear::schema
