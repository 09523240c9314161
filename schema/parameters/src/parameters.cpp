// The parameter registry. Adding a parameter is one entry below or in recording_parameters.cpp
// (restitution and threads are the examples of an identity parameter left out of the canonical
// text at its default, and of a parameter that is not identity at all). The option of simulate,
// the campaign key, the identity, the column and the JSON key follow;
// tests/parameters/parameters_test.cpp then prints the new key table for docs/campaigns.md.
#include "spinshear/schema/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "parameter_entries.hpp"
#include "spinshear/schema/initial_state.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/window_target.hpp"

namespace spinshear::schema {

using namespace entries;

namespace {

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

std::vector<Parameter> make_registry() {
  std::vector<Parameter> r;
  const Bound zero_open{0.0, true};

  // --- the scene (engine::Scene, physics.md §1) ---
  {
    Parameter p = declared_parameter(engine::scene_parameters::nu, "--nu",
                                     "area fraction ν (a warning above 0.85)");
    p.symbol = "ν";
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
    p.symbol = "μ";
    p.axis = true;
    stored_as(
        p, "mu", [](const RunSpec& s) { return s.scene.mu; }, "mu");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.mu = real(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p = declared_parameter(engine::scene_parameters::gamma_dot, "--gamma-dot",
                                     "shear rate γ̇ (0: no shear, plain periodic box)");
    p.symbol = "γ̇";
    p.axis = true;
    stored_as(
        p, "gamma_dot", [](const RunSpec& s) { return s.scene.gamma_dot; }, "gamma_dot");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.gamma_dot = real(v); };
    r.push_back(std::move(p));
  }
  {
    Parameter p = declared_parameter(engine::scene_parameters::tau, "--tau",
                                     "external torque τ̃ (physics.md §4: τ̃ > 0 gives R < 0)");
    p.symbol = "τ̃";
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
    p.symbol = "τ̃/γ̇²";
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
    p.symbol = "L";
    p.resolution = true;  // the finite-size error of a homogeneous flow (docs/accuracy.md)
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
    p.symbol = "Δt";
    p.resolution = true;  // the integration error (docs/accuracy.md)
    stored_as(
        p, "dt", [](const RunSpec& s) { return s.scene.dt; }, "dt");
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.scene.dt = real(v); };
    r.push_back(std::move(p));
  }
  {  // identity, but left out of the canonical text at e = 1: stored runs keep their ids
    Parameter p = declared_parameter(engine::law_parameters::restitution, "--restitution",
                                     "normal restitution coefficient e of the normal law's "
                                     "dashpot (1: none)");
    p.symbol = "e";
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
    p.symbol = "κ_t/κ_n";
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
    p.canonical_text = [](const std::string& text) {
      return engine::to_string(engine::size_distribution_from_string(text));
    };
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
    p.state_neutral = true;  // the start, forgotten by the warm-up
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
      p.state_neutral = true;  // how long the state is approached, not the state
      // "auto" is its own identity, distinct from every number of steps.
      p.identity_text = [](const RunSpec& s) {
        return std::optional<std::string>(
            s.auto_warmup.active ? std::string("auto") : std::to_string(s.protocol.warmup_steps));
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
    p.apply = [field](ResolvedRun& run, const ParameterValue& v) {
      if (std::holds_alternative<std::string>(v)) {  // "auto" (physics.md §13)
        run.warmup_auto = true;
        run.*field = kAutoFirstWarmupStrain;
        return;
      }
      run.*field = real(v);
    };
    if (warmup && strain) {
      p.word = "auto";
      p.help += ", or \"auto\": chosen by the drift test of σ̃_+, p̃ and T̃ (physics.md §13)";
    }
    r.push_back(std::move(p));
  };
  window("warmup_strain", "--warmup-strain", 2.0, true, true);
  window("warmup_time", "--warmup-time", 0.0, false, true);
  window("measure_strain", "--measure-strain", 5.0, true, false);
  window("measure_time", "--measure-time", 0.0, false, false);
  {  // the cap of warmup_strain = "auto": identity only for an auto warm-up
    Parameter p = real_parameter(
        "max_warmup_strain", "--max-warmup-strain", kAutoMaxWarmupStrain, zero_open, std::nullopt,
        "",
        "cap of warmup_strain = \"auto\": a warm-up never longer than this strain (the last "
        "window is then kept, not stationary)");
    p.default_text = significant(kAutoMaxWarmupStrain, 10) + " (with warmup_strain = \"auto\")";
    p.identity_key = "max_warmup_steps";
    p.state_neutral = true;    // the cap of the warm-up: how the state is approached
    p.omit_at_default = true;  // and left out of every warm-up given as a number
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (!s.auto_warmup.active) return std::nullopt;
      return std::to_string(s.auto_warmup.max_warmup_steps);
    };
    p.column = "max_warmup_steps";
    p.column_type = ColumnType::integer;
    p.json_key = "max_warmup_steps";
    p.stored = [](const RunSpec& s) {
      return s.auto_warmup.active ? ParameterValue(s.auto_warmup.max_warmup_steps)
                                  : ParameterValue();
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.max_warmup_strain = real(v); };
    r.push_back(std::move(p));
  }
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
    p.state_neutral = true;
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
    p.state_neutral = true;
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
    p.state_neutral = true;  // it stops an unstable run; a run it did not stop is the same
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.protocol.overlap_limit = real(v);
    };
    r.push_back(std::move(p));
  }

  add_recording_parameters(r);
  return r;
}

}  // namespace

const std::vector<Parameter>& parameters() {
  static const std::vector<Parameter> registry = make_registry();
  return registry;
}

const Parameter* find_parameter(std::string_view name) {
  for (const auto& p : parameters())
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<const Parameter*> state_parameters() {
  std::vector<const Parameter*> state;
  for (const auto& p : parameters()) {
    if (p.identity_key.empty() || p.column.empty() || p.state_neutral) continue;
    if (p.name == "seed" || p.name == "replica" || p.name == "tau_scaled") continue;
    if (std::any_of(state.begin(), state.end(),
                    [&p](const Parameter* q) { return q->column == p.column; }))
      continue;
    state.push_back(&p);
  }
  return state;
}

std::string symbol_of(const Parameter& p) {
  return p.symbol.empty() ? p.name : p.symbol;
}

std::vector<std::string> parameter_names() {
  std::vector<std::string> names;
  for (const auto& p : parameters()) names.push_back(p.name);
  return names;
}

}  // namespace spinshear::schema
