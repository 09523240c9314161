#pragma once
// The parameter registry: every run parameter once, with its type, default, allowed range,
// unit and help, whether it is part of the run's identity, and where it goes (the RunSpec, the
// runs table, the JSON of `simulate`). The command line of `simulate`, the campaign reader, the
// canonical text, the runs table's INSERT and the key table of docs/campaigns.md come from it
// (or are checked against it by a test), so both entry points accept the same values with the
// same names and defaults, and refuse the same values with the same message.
//
// Adding a parameter is one entry in parameters.cpp (plus its field in the engine's Scene or
// NumericalOptions and, if it gets a column, a migration). A new identity parameter sets
// omit_at_default, so runs at its default keep their canonical text and id.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "spinshear/engine/contact_laws.hpp"
#include "spinshear/engine/scene.hpp"
#include "spinshear/schema/memory_budget.hpp"
#include "spinshear/schema/run_spec.hpp"

namespace spinshear::schema {

/// A parameter's value: none (no default), a real number, a count, a flag or a choice or path.
using ParameterValue = std::variant<std::monostate, double, std::uint64_t, bool, std::string>;

/// `interval`: a number of steps (a count) or a strain (a real, converted to steps like a
/// window); an integer is read as steps, a number with a fraction or an exponent as a strain.
/// `path`: a file name (a string); a campaign reads it relative to the campaign file.
/// `fractions`: a table of observable name → relative standard error in (0, 1), given as text
/// "sigma_plus=0.02,Phi=0.03" (a campaign's TOML table becomes that text); the value is the
/// text (schema/window_target.hpp reads and checks it).
/// `table`: a kind and its keys, given as text "bidisperse,ratio=1.4,fraction=0.5" (a
/// campaign's TOML table { kind = "bidisperse", ratio = 1.4, ... } becomes that text); the
/// value is the text, which the parameter's check_text reads and checks.
enum class ParameterType { real, count, flag, choice, interval, path, fractions, table };
/// Where a user gives the parameter: both entry points, or one of them only (a campaign
/// derives the seed and the replica of every run; `simulate` takes them as options).
enum class ParameterScope { everywhere, command_line };
enum class ColumnType { real, integer, text };

/// One end of an allowed interval.
struct Bound {
  double value = 0;
  bool open = false;  ///< true: the value itself is not allowed
};

/// What the registry resolves: the run's specification and how it is executed (the checkpoint
/// intervals change no result and so are not part of the identity).
struct ResolvedRun {
  RunSpec spec;
  std::uint64_t checkpoint_every_steps = 0;
  double checkpoint_seconds = 600.0;
  // The windows as given; resolve() turns them into spec.protocol's steps.
  double warmup_strain = -1, warmup_time = -1, measure_strain = -1, measure_time = -1;
  double max_measure_strain = -1;    ///< the cap of a targeted window; < 0: not given
  bool warmup_auto = false;          ///< warmup_strain = "auto"
  double max_warmup_strain = -1;     ///< the cap of an auto warm-up; < 0: not given
  std::optional<double> tau_scaled;  ///< τ̃/γ̇² when the torque was given that way
};

struct Parameter {
  std::string name;    ///< the campaign key; "record.gr" is `record = { gr = .. }`
  std::string option;  ///< the option of `simulate` ("--record" for the record.* flags)
  std::vector<std::string> aliases;  ///< older option spellings that still work
  ParameterType type = ParameterType::real;
  ParameterValue default_value;  ///< monostate: no default (see default_text)
  std::string default_text;      ///< for help and docs when the default is not a plain value
  std::optional<Bound> lower, upper;
  std::vector<std::string> choices;  ///< for a choice
  /// A word a real parameter takes instead of a number (warmup_strain = "auto"); "" for none.
  std::string word;
  std::string unit;  ///< reduced units, e.g. "t_col"; "" for a pure number
  std::string help;  ///< one line
  /// How legends name it ("e", "Δt"); "" for its name.
  std::string symbol;
  /// Parameters of one group are forms of one quantity (the torque, a window): give one.
  std::string group;
  bool axis = false;  ///< may be an axis of a campaign's grid
  ParameterScope scope = ParameterScope::everywhere;
  /// Parameters whose values this one gives (a file that holds the box and the disks): they
  /// may not be given with it (resolve refuses the pair, naming this one).
  std::vector<std::string> gives;
  /// The value is written into a store: `simulate` takes it only with --db.
  bool needs_store = false;
  /// Applied after every other parameter (and the torque), because its value depends on
  /// theirs: a strain between frames needs γ̇ and Δt, a file is read with the overlap limit.
  bool apply_last = false;

  /// The key of the canonical text ("" when not part of the identity); several forms of one
  /// quantity share the key (warmup_strain and warmup_time give warmup_steps).
  std::string identity_key;
  /// A parameter added after runs were stored: left out of the canonical text at its default,
  /// so those runs keep their ids.
  bool omit_at_default = false;
  /// Part of the identity but not of the stationary state an analysis measures: what is
  /// measured and recorded (sampling, g(r) binning), when an unstable run stops, how the state
  /// is reached (the initial velocities, the warm-up). Runs that differ only in it measure one
  /// state, so the analysis does not tell them apart.
  bool state_neutral = false;
  /// A numerical resolution of the run (Δt, L): it sets how accurately the state is measured,
  /// not which state it is. A planned study chooses it per point (`plan --tolerance`), so the
  /// analysis does not split a series by it, unless the study measures one physical point at
  /// several values of it (a resolution study: docs/analysis.md).
  bool resolution = false;
  /// The text of identity_key for a spec; nullopt leaves the key out (e.g. g(r) binning when no
  /// g(r) is recorded).
  std::function<std::optional<std::string>(const RunSpec&)> identity_text;

  std::string column;  ///< in the runs table ("" for none)
  ColumnType column_type = ColumnType::real;
  std::string json_key;  ///< in `simulate --json` ("" for none)
  /// The value stored in the column and the JSON.
  std::function<ParameterValue(const RunSpec&)> stored;
  /// Puts the (checked) value into the run.
  std::function<void(ResolvedRun&, const ParameterValue&)> apply;
  /// For a table: reads the text and throws engine::SceneError naming the key and its range.
  std::function<void(const std::string&)> check_text;
  /// table: the canonical text of a given text (keys in one order, numbers as stored), so that
  /// two spellings of one value compare equal (a campaign's `where`); null: the text itself.
  std::function<std::string(const std::string&)> canonical_text;
  /// For a table: its kinds and keys with their ranges (from the engine's declarations).
  std::string table_allowed;

  /// "in (0, 0.2) [t_col]", ">= 8 [a]", "'capped' or 'sign'", "an integer >= 1".
  std::string allowed() const;
  /// The default as the help and the doc show it.
  std::string default_description() const;
};

/// Every parameter, in the order of the docs.
const std::vector<Parameter>& parameters();
/// nullptr when no parameter has that name.
const Parameter* find_parameter(std::string_view name);
/// The names of all parameters (for "did you mean").
std::vector<std::string> parameter_names();

/// The parameters that make runs different states of the flow, one per runs column: every
/// identity parameter with a column that is not state_neutral, but the seed and the replica
/// (replicas of one state), in the registry's order. The analysis groups runs by them; the
/// torque is tau (tau_scaled shares its identity key).
std::vector<const Parameter*> state_parameters();
/// The symbol a legend shows: p.symbol, else p.name.
std::string symbol_of(const Parameter& p);

/// The values a user gave, by parameter name (the rest take their defaults).
using GivenValues = std::map<std::string, ParameterValue, std::less<>>;

/// Text as typed on a command line into a value of `p`'s type. Refuses, naming the parameter:
/// an empty value, trailing characters, hexadecimal, a sign or exponent on a count, a count
/// beyond 2^64 - 1. Throws engine::SceneError with key p.name.
ParameterValue parse_value(const Parameter& p, std::string_view text);
/// Checks a value's type and range; throws engine::SceneError with key p.name and the message
/// "<name> must be <allowed>, got <value>".
void check_value(const Parameter& p, const ParameterValue& value);

/// check_value for every given value: all the errors, not just the first (a campaign reports
/// each key that is wrong).
std::vector<engine::SceneError> check_values(const GivenValues& given);

struct ResolveOptions {
  /// Refuse a run whose estimated memory is beyond this many bytes; 0: the machine's memory.
  double max_memory_bytes = 0;
};

/// Resolves a run: checks every given value, takes the defaults for the rest, applies the
/// cross-checks (one form per group, τ̃/γ̇² and strain windows need γ̇ > 0, a window fits in
/// 2^62 steps, the memory of the scene fits the limit) and validates the result with
/// schema::validate. Throws engine::SceneError naming the parameter.
ResolvedRun resolve(const GivenValues& given, const ResolveOptions& options = {});

/// The first window's warm-up of warmup_strain = "auto" (the default strain of warmup_strain),
/// and the default cap of its warm-up.
inline constexpr double kAutoFirstWarmupStrain = 2.0;
inline constexpr double kAutoMaxWarmupStrain = 50.0;

/// The canonical text of a spec (RunSpec::canonical): one "key=value" line per identity key.
/// legacy: the text of identity version 1, with the line measure_steps=N.
std::string canonical_text(const RunSpec& spec, bool legacy = false);

/// A value as the messages and docs show it (10 significant digits for a real).
std::string to_text(const ParameterValue& value);
/// Two values of one parameter alike, NaN (a parameter that does not apply, as κ_t/κ_n without
/// the spring) alike to NaN: how series, grids and legends tell states apart.
bool same_value(const ParameterValue& a, const ParameterValue& b);

/// The parameter table of docs/campaigns.md (Markdown), generated from the registry.
std::string parameter_table_markdown();

}  // namespace spinshear::schema
