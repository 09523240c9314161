// Campaign files: parse with toml++, check every key against the reference of
// docs/campaigns.md, expand the grid blocks × replicas, apply the overrides and validate every
// run with schema::validate. All problems are collected and thrown together.
#include "spinshear/runner/campaign.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "spinshear/schema/initial_state.hpp"
#include "spinshear/schema/lammps_files.hpp"

namespace spinshear::runner {

std::string Diagnostic::to_string() const {
  std::string text = file;
  if (line > 0) text += ":" + std::to_string(line);
  text += ": ";
  if (!key.empty()) text += key + ": ";
  return text + message;
}

namespace {
std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (const auto& d : diagnostics) {
    if (!text.empty()) text += "\n";
    text += d.to_string();
  }
  return text;
}
}  // namespace

CampaignError::CampaignError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

double PlannedRun::particle_steps() const {
  return static_cast<double>(particle_count()) * static_cast<double>(steps());
}

double Campaign::particle_steps() const {
  double total = 0.0;
  for (const auto& run : runs) total += run.particle_steps();
  return total;
}

std::uint64_t run_seed(std::uint64_t campaign_seed, std::uint64_t replica) {
  auto splitmix64 = [](std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  return splitmix64(splitmix64(campaign_seed) + replica);
}

std::size_t levenshtein(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = 0;
  for (const auto& c : candidates) {
    const std::size_t d = levenshtein(name, c);
    if (best.empty() || d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  const std::size_t tolerated = name.size() <= 3 ? 1 : name.size() <= 8 ? 2 : 3;
  if (!best.empty() && best_distance <= tolerated) return best;
  // "warmup" for "warmup_strain" and "boxsize" for "box": a name that is the start of another
  // is a typo too.
  for (const auto& c : candidates)
    if (c.size() > name.size() && c.compare(0, name.size(), name) == 0 && name.size() >= 2)
      return c;
  std::string longest;
  for (const auto& c : candidates)
    if (c.size() >= 2 && c.size() < name.size() && name.compare(0, c.size(), c) == 0 &&
        c.size() > longest.size())
      longest = c;
  return longest;
}

namespace {

// ---------------------------------------------------------------------------------------------
// Values with the place in the file they came from.

struct Origin {
  std::uint32_t line = 0;
  std::string key;  // dotted path
};

template <class T>
struct Sourced {
  T value{};
  Origin origin;
};

std::uint32_t line_of(const toml::node& node) {
  return node.source().begin.line;
}

std::string number_text(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

double round_significant(double value, int digits) {
  if (value == 0.0 || !std::isfinite(value)) return value;
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return std::strtod(buffer, nullptr);
}

bool same_value(double a, double b) {
  return a == b || std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

std::string join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string text;
  for (const auto& item : items) {
    if (!text.empty()) text += separator;
    text += item;
  }
  return text;
}

// ---------------------------------------------------------------------------------------------
// The settings of a run: [scene] gives the defaults, an axis value or an override replaces a
// field. Every field remembers where it was set, so a failed validation names that line.

struct Settings {
  std::optional<Sourced<double>> nu, mu, gamma_dot, tau, tau_scaled;
  std::optional<Sourced<double>> box, dt, velocity_noise, overlap_limit, checkpoint_seconds;
  std::optional<Sourced<double>> warmup_strain, warmup_time, measure_strain, measure_time;
  std::optional<Sourced<double>> gr_range, gr_bin_width, g0_fit_width, profile_bin_width;
  std::optional<Sourced<std::uint64_t>> sample_interval, gr_interval, replicas;
  std::optional<Sourced<engine::FrictionRule>> friction;
  std::optional<Sourced<bool>> record_collisions, record_samples, record_gr;
  std::optional<Sourced<std::uint64_t>> record_snapshots;  // steps between frames
  std::optional<Sourced<double>> record_snapshot_strain;    // or the strain between them
  std::optional<Sourced<std::string>> initial;              // a LAMMPS data file to start from
};

enum class Group { single, torque, warmup, measure };

struct DoubleKey {
  const char* name;
  std::optional<Sourced<double>> Settings::*field;
  const char* allowed;
  Group group;
};

// The allowed ranges are those of engine::validate and schema::validate (physics.md §1),
// which check every expanded run; they are repeated here for the messages.
const DoubleKey kDoubleKeys[] = {
    {"nu", &Settings::nu, "area fraction, in (0, 0.9069)", Group::single},
    {"mu", &Settings::mu, "friction coefficient, >= 0", Group::single},
    {"gamma_dot", &Settings::gamma_dot, "shear rate [1/t_col], >= 0", Group::single},
    {"tau", &Settings::tau, "torque tau~ [1/t_col^2], finite", Group::torque},
    {"tau_scaled", &Settings::tau_scaled, "torque tau~/gamma_dot^2, finite (needs gamma_dot > 0)",
     Group::torque},
    {"box", &Settings::box, "box side L [a], >= 8", Group::single},
    {"dt", &Settings::dt, "time step [t_col], in (0, 0.2)", Group::single},
    {"velocity_noise", &Settings::velocity_noise,
     "initial velocity noise [a/t_col], >= 0 (default a*gamma_dot)", Group::single},
    {"overlap_limit", &Settings::overlap_limit, "largest tolerated overlap [a], in (0, 1)",
     Group::single},
    {"checkpoint_seconds", &Settings::checkpoint_seconds,
     "wall-clock seconds between checkpoints, > 0", Group::single},
    {"warmup_strain", &Settings::warmup_strain, "warm-up window as a strain, >= 0", Group::warmup},
    {"warmup_time", &Settings::warmup_time, "warm-up window [t_col], >= 0", Group::warmup},
    {"measure_strain", &Settings::measure_strain, "measurement window as a strain, > 0",
     Group::measure},
    {"measure_time", &Settings::measure_time, "measurement window [t_col], > 0", Group::measure},
    {"gr_range", &Settings::gr_range, "g(r) up to this distance [a], > 2 + gr_bin_width",
     Group::single},
    {"gr_bin_width", &Settings::gr_bin_width, "g(r) bin width [a], > 0", Group::single},
    {"g0_fit_width", &Settings::g0_fit_width,
     "g0 fit over [2a, 2a + w], w [a] in [gr_bin_width, gr_range - 2)", Group::single},
    {"profile_bin_width", &Settings::profile_bin_width,
     "bin width of the profiles across y [a], in (0, box]", Group::single},
};

struct UIntKey {
  const char* name;
  std::optional<Sourced<std::uint64_t>> Settings::*field;
  std::uint64_t minimum;
  const char* allowed;
};

const UIntKey kUIntKeys[] = {
    {"sample_interval", &Settings::sample_interval, 1, "steps between samples, an integer >= 1"},
    {"gr_interval", &Settings::gr_interval, 1, "samples between g(r) evaluations, an integer >= 1"},
    {"replicas", &Settings::replicas, 1, "independent repetitions, an integer >= 1"},
};

struct BoolKey {
  const char* name;
  std::optional<Sourced<bool>> Settings::*field;
};

const BoolKey kRecordKeys[] = {
    {"collisions", &Settings::record_collisions},
    {"samples", &Settings::record_samples},
    {"gr", &Settings::record_gr},
};

const std::vector<std::string> kAxes = {"nu", "mu", "gamma_dot", "tau", "tau_scaled"};
bool is_axis(const std::string& key) {
  return std::find(kAxes.begin(), kAxes.end(), key) != kAxes.end();
}

void merge(Settings& base, const Settings& top) {
  std::set<Group> replaced;
  for (const auto& k : kDoubleKeys)
    if (k.group != Group::single && top.*k.field) replaced.insert(k.group);
  for (const auto& k : kDoubleKeys) {
    if (k.group == Group::single) {
      if (top.*k.field) base.*k.field = top.*k.field;
    } else if (replaced.count(k.group)) {
      // One form of a window or of the torque replaces the other form.
      base.*k.field = top.*k.field;
    }
  }
  for (const auto& k : kUIntKeys)
    if (top.*k.field) base.*k.field = top.*k.field;
  for (const auto& k : kRecordKeys)
    if (top.*k.field) base.*k.field = top.*k.field;
  if (top.record_snapshots || top.record_snapshot_strain) {  // one form replaces the other
    base.record_snapshots = top.record_snapshots;
    base.record_snapshot_strain = top.record_snapshot_strain;
  }
  if (top.initial) base.initial = top.initial;
  if (top.friction) base.friction = top.friction;
}

// ---------------------------------------------------------------------------------------------
// Grid blocks and overrides as read from the file.

struct AxisValue {
  double value = 0;
  Origin origin;
};

struct Axis {
  std::string name;
  Origin origin;
  std::vector<AxisValue> values;
};

struct GridBlock {
  std::string name;
  Origin origin;
  std::vector<Axis> axes;
  bool valid = true;
  const Axis* axis(const std::string& name_of_axis) const {
    for (const auto& a : axes)
      if (a.name == name_of_axis) return &a;
    return nullptr;
  }
};

struct Condition {
  std::string key;  // an axis or "grid"
  Origin origin;
  std::vector<double> values;  // any of
  std::optional<double> minimum, maximum;
  std::vector<std::string> grids;
};

struct Override {
  std::size_t index = 0;  // 1-based
  Origin origin;
  Origin where_origin;
  std::vector<Condition> where;
  Settings set;
  bool valid = true;
  std::size_t matched = 0;
};

/// The axis values of one grid point, as conditions see them.
struct Point {
  double nu = 0, mu = 0, gamma_dot = 0, tau = 0, tau_scaled = 0;
  schema::TorqueForm form = schema::TorqueForm::tau;
  double value(const std::string& key) const {
    if (key == "nu") return nu;
    if (key == "mu") return mu;
    if (key == "gamma_dot") return gamma_dot;
    if (key == "tau") return tau;
    return tau_scaled;
  }
  std::string describe() const {
    std::string text = "nu = " + number_text(nu) + ", mu = " + number_text(mu) +
                       ", gamma_dot = " + number_text(gamma_dot) + ", ";
    text += form == schema::TorqueForm::tau ? "tau = " + number_text(tau)
                                            : "tau_scaled = " + number_text(tau_scaled);
    return text;
  }
};

bool matches(const Condition& c, const Point& p, const std::string& grid) {
  if (c.key == "grid") return std::find(c.grids.begin(), c.grids.end(), grid) != c.grids.end();
  const double v = p.value(c.key);
  if (!std::isfinite(v)) return false;
  if (!c.values.empty())
    return std::any_of(c.values.begin(), c.values.end(),
                       [v](double w) { return same_value(v, w); });
  if (c.minimum && !(v >= *c.minimum || same_value(v, *c.minimum))) return false;
  if (c.maximum && !(v <= *c.maximum || same_value(v, *c.maximum))) return false;
  return true;
}

// ---------------------------------------------------------------------------------------------

class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  Campaign run(std::string_view text);

 private:
  void error(const Origin& at, std::string message) {
    diagnostics_.push_back(Diagnostic{file_, at.line, at.key, std::move(message)});
  }
  void unknown_key(const Origin& at, const std::string& name,
                   const std::vector<std::string>& allowed, const std::string& where);

  std::optional<double> number(const toml::node& node, const Origin& at,
                               const std::string& allowed);
  std::optional<std::uint64_t> unsigned_integer(const toml::node& node, const Origin& at,
                                                std::uint64_t minimum, const std::string& allowed);
  std::optional<std::string> string(const toml::node& node, const Origin& at,
                                    const std::string& allowed);
  std::optional<bool> boolean(const toml::node& node, const Origin& at, const std::string& allowed);
  const toml::table* table(const toml::node& node, const Origin& at, const std::string& allowed);

  void read_campaign(const toml::table& table, std::uint32_t line);
  Settings read_settings(const toml::table& table, const std::string& path, bool is_override);
  void read_grid(const toml::table& table, const std::string& path,
                 const std::string& default_name);
  std::optional<Axis> read_axis(const toml::node& node, const Origin& at);
  void read_range(const toml::table& range, const Origin& at, Axis& axis);
  void read_override(const toml::table& table, std::size_t index);
  void expand();
  void build_run(const Settings& s, const Point& point, const GridBlock& block,
                 const std::vector<std::size_t>& applied, std::uint64_t replica);
  Origin origin_of(const Settings& s, const std::string& engine_key) const;

  std::string file_;
  std::vector<Diagnostic> diagnostics_;
  Campaign campaign_;
  bool have_campaign_ = false, have_seed_ = false;
  Settings scene_;
  Origin scene_origin_{1, "scene"};
  std::vector<GridBlock> grids_;
  std::vector<Override> overrides_;
  // Validation errors of expanded runs, folded by (line, key, message).
  struct Folded {
    std::size_t diagnostic;
    std::size_t more = 0;
  };
  std::map<std::tuple<std::uint32_t, std::string, std::string>, Folded> folded_;
  std::map<std::string, std::size_t> run_of_id_;
  std::size_t duplicate_points_ = 0;
  std::set<double> dense_nu_;
  std::map<std::string, std::shared_ptr<const schema::InitialState>> initial_states_;
};

void Parser::unknown_key(const Origin& at, const std::string& name,
                         const std::vector<std::string>& allowed, const std::string& where) {
  std::string message = "unknown key in " + where;
  const std::string suggestion = nearest_name(name, allowed);
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  message += " (allowed: " + join(allowed) + ")";
  error(at, message);
}

std::optional<double> Parser::number(const toml::node& node, const Origin& at,
                                     const std::string& allowed) {
  if (const auto* v = node.as_floating_point()) return v->get();
  if (const auto* v = node.as_integer()) return static_cast<double>(v->get());
  error(at, "expected a number (" + allowed + "), got " + type_name(node));
  return std::nullopt;
}

std::optional<std::uint64_t> Parser::unsigned_integer(const toml::node& node, const Origin& at,
                                                      std::uint64_t minimum,
                                                      const std::string& allowed) {
  const auto* v = node.as_integer();
  if (v == nullptr) {
    error(at, "expected an integer (" + allowed + "), got " + type_name(node));
    return std::nullopt;
  }
  if (v->get() < 0 || static_cast<std::uint64_t>(v->get()) < minimum) {
    error(at, "must be " + allowed + ", got " + std::to_string(v->get()));
    return std::nullopt;
  }
  return static_cast<std::uint64_t>(v->get());
}

std::optional<std::string> Parser::string(const toml::node& node, const Origin& at,
                                          const std::string& allowed) {
  if (const auto* v = node.as_string()) return v->get();
  error(at, "expected a string (" + allowed + "), got " + type_name(node));
  return std::nullopt;
}

std::optional<bool> Parser::boolean(const toml::node& node, const Origin& at,
                                    const std::string& allowed) {
  if (const auto* v = node.as_boolean()) return v->get();
  error(at, "expected true or false (" + allowed + "), got " + type_name(node));
  return std::nullopt;
}

const toml::table* Parser::table(const toml::node& node, const Origin& at,
                                 const std::string& allowed) {
  if (const auto* t = node.as_table()) return t;
  error(at, "expected a table (" + allowed + "), got " + type_name(node));
  return nullptr;
}

void Parser::read_campaign(const toml::table& table, std::uint32_t line) {
  have_campaign_ = true;
  const std::vector<std::string> allowed = {"name", "description", "seed", "replicas"};
  for (auto&& [k, node] : table) {
    const std::string key(k.str());
    const Origin at{line_of(node), "campaign." + key};
    if (key == "name") {
      if (auto v = string(node, at, "the campaign's name; it does not change any run"))
        campaign_.name = *v;
    } else if (key == "description") {
      if (auto v = string(node, at, "free text")) campaign_.description = *v;
    } else if (key == "seed") {
      if (auto v = unsigned_integer(node, at, 0, "an integer >= 0")) {
        campaign_.seed = *v;
        have_seed_ = true;
      }
    } else if (key == "replicas") {
      if (auto v = unsigned_integer(node, at, 1, "an integer >= 1")) campaign_.replicas = *v;
    } else {
      unknown_key(at, key, allowed, "[campaign]");
    }
  }
  if (!have_seed_ && std::none_of(diagnostics_.begin(), diagnostics_.end(),
                                  [](const Diagnostic& d) { return d.key == "campaign.seed"; }))
    error({line, "campaign.seed"},
          "missing: every run's seed derives from it (an integer >= 0, e.g. seed = 1)");
}

Settings Parser::read_settings(const toml::table& table, const std::string& path,
                               bool is_override) {
  Settings s;
  std::vector<std::string> allowed;
  for (const auto& k : kDoubleKeys)
    if (!is_override || !is_axis(k.name)) allowed.emplace_back(k.name);
  for (const auto& k : kUIntKeys)
    if (is_override || std::string(k.name) != "replicas") allowed.emplace_back(k.name);
  allowed.emplace_back("friction");
  allowed.emplace_back("record");
  allowed.emplace_back("initial");
  const std::string where = is_override ? path : "[" + path + "]";

  for (auto&& [k, node] : table) {
    const std::string key(k.str());
    const Origin at{line_of(node), path + "." + key};
    if (is_override && is_axis(key)) {
      error(at,
            "is a grid axis and an override cannot set it; give these runs their own [[grid]] "
            "block (an override may set: " +
                join(allowed) + ")");
      continue;
    }
    if (!is_override && key == "replicas") {
      error(at, "belongs in [campaign] (an [[override]] may also set it)");
      continue;
    }
    bool known = false;
    for (const auto& d : kDoubleKeys) {
      if (key != d.name) continue;
      known = true;
      if (auto v = number(node, at, d.allowed)) {
        const std::string name = d.name;
        // Ranges the engine does not check itself (it treats these as numerical options).
        if (name == "velocity_noise" && !(std::isfinite(*v) && *v >= 0.0))
          error(at, std::string("must be ") + d.allowed + ", got " + number_text(*v));
        else if (name == "checkpoint_seconds" && !(std::isfinite(*v) && *v > 0.0))
          error(at, std::string("must be ") + d.allowed + ", got " + number_text(*v));
        else
          s.*d.field = Sourced<double>{*v, at};
      }
    }
    for (const auto& u : kUIntKeys) {
      if (key != u.name) continue;
      known = true;
      if (auto v = unsigned_integer(node, at, u.minimum, u.allowed))
        s.*u.field = Sourced<std::uint64_t>{*v, at};
    }
    if (known) continue;
    if (key == "friction") {
      if (auto v = string(node, at, "'capped' or 'sign'")) {
        if (*v == "capped" || *v == "sign")
          s.friction = Sourced<engine::FrictionRule>{engine::friction_rule_from_string(*v), at};
        else
          error(at,
                "must be 'capped' (the consistent discretisation, default) or 'sign' (the raw "
                "sign law), got '" +
                    *v + "'");
      }
    } else if (key == "initial") {
      if (auto v = string(node, at, "a LAMMPS data file of disks (relative to the campaign file)"))
        s.initial = Sourced<std::string>{*v, at};
    } else if (key == "record") {
      const auto* record =
          this->table(node, at,
                      "{ collisions = bool, samples = bool, gr = bool, snapshots = steps or "
                      "strain }");
      if (record == nullptr) continue;
      for (auto&& [rk, rnode] : *record) {
        const std::string rkey(rk.str());
        const Origin rat{line_of(rnode), at.key + "." + rkey};
        bool found = rkey == "snapshots";
        const char* frames = "steps between frames (an integer >= 1) or the strain (a float > 0)";
        if (found && rnode.is_floating_point()) {
          const double strain = rnode.as_floating_point()->get();
          if (std::isfinite(strain) && strain > 0.0)
            s.record_snapshot_strain = Sourced<double>{strain, rat};
          else
            error(rat, std::string("must be ") + frames + ", got " + number_text(strain));
        } else if (found) {
          if (auto v = unsigned_integer(rnode, rat, 1, frames))
            s.record_snapshots = Sourced<std::uint64_t>{*v, rat};
        }
        for (const auto& b : kRecordKeys) {
          if (rkey != b.name) continue;
          found = true;
          if (auto v = boolean(rnode, rat, "record it or not")) s.*b.field = Sourced<bool>{*v, rat};
        }
        if (!found)
          unknown_key(rat, rkey, {"collisions", "samples", "gr", "snapshots"}, at.key);
      }
    } else {
      unknown_key(at, key, allowed, where);
    }
  }
  // Two forms of one quantity in the same table: name the later one.
  auto conflict = [&](const std::optional<Sourced<double>>& a,
                      const std::optional<Sourced<double>>& b, const char* a_name,
                      const char* b_name, const char* what) {
    if (!a || !b) return;
    const auto& later = a->origin.line > b->origin.line ? a->origin : b->origin;
    const auto& earlier = a->origin.line > b->origin.line ? b->origin : a->origin;
    error(later, std::string("give ") + what + " as " + a_name + " or as " + b_name +
                     ", not both (the other form is on line " + std::to_string(earlier.line) + ")");
  };
  conflict(s.tau, s.tau_scaled, "tau", "tau_scaled", "the torque");
  conflict(s.warmup_strain, s.warmup_time, "warmup_strain", "warmup_time", "the warm-up window");
  conflict(s.measure_strain, s.measure_time, "measure_strain", "measure_time",
           "the measurement window");
  return s;
}

void Parser::read_range(const toml::table& range, const Origin& at, Axis& axis) {
  std::optional<double> from, to;
  std::optional<std::uint64_t> count;
  bool logarithmic = false;
  bool ok = true;
  for (auto&& [k, node] : range) {
    const std::string key(k.str());
    const Origin kat{line_of(node), at.key + "." + key};
    if (key == "from") {
      from = number(node, kat, "first value of the range");
      ok = ok && from.has_value();
    } else if (key == "to") {
      to = number(node, kat, "last value of the range");
      ok = ok && to.has_value();
    } else if (key == "count") {
      count = unsigned_integer(node, kat, 1, "number of values, an integer >= 1");
      ok = ok && count.has_value();
    } else if (key == "log") {
      auto v = boolean(node, kat, "true: geometric spacing");
      logarithmic = v.value_or(false);
      ok = ok && v.has_value();
    } else {
      unknown_key(kat, key, {"from", "to", "count", "log"}, "a range table");
      ok = false;
    }
  }
  if (!ok) return;
  if (!from || !to || !count) {
    error(at,
          "a range needs from, to and count: { from = 0.1, to = 0.8, count = 8 } (and "
          "optionally log = true)");
    return;
  }
  if (*count == 1 && *from != *to) {
    error(at, "a range with count = 1 needs from = to (or use a list)");
    return;
  }
  if (logarithmic && !(*from > 0.0 && *to > 0.0)) {
    error(at, "log = true needs from > 0 and to > 0, got from = " + number_text(*from) +
                  ", to = " + number_text(*to));
    return;
  }
  for (std::uint64_t i = 0; i < *count; ++i) {
    double value = *from;
    if (*count > 1) {
      const double f = static_cast<double>(i) / static_cast<double>(*count - 1);
      value = logarithmic ? *from * std::pow(*to / *from, f) : *from + f * (*to - *from);
      // 12 significant digits: the range's 0.30000000000000004 is the list's 0.3, the same run.
      value = i + 1 == *count ? *to : round_significant(value, 12);
    }
    axis.values.push_back({value, at});
  }
}

std::optional<Axis> Parser::read_axis(const toml::node& node, const Origin& at) {
  Axis axis{at.key.substr(at.key.rfind('.') + 1), at, {}};
  std::string allowed;
  for (const auto& d : kDoubleKeys)
    if (axis.name == d.name) allowed = d.allowed;
  const std::size_t errors = diagnostics_.size();
  if (const auto* array = node.as_array()) {
    for (const auto& element : *array) {
      const Origin eat{line_of(element), at.key};
      if (auto v = number(element, eat, allowed)) axis.values.push_back({*v, eat});
    }
  } else if (const auto* range = node.as_table()) {
    read_range(*range, at, axis);
  } else if (node.is_number()) {
    axis.values.push_back({*number(node, at, allowed), at});
  } else {
    error(at,
          "expected a list of numbers, a number or a range { from = .., to = .., count = .. } (" +
              allowed + "), got " + type_name(node));
  }
  if (diagnostics_.size() != errors) return std::nullopt;
  if (axis.values.empty()) {
    error(at, "empty grid: the axis has no values (give at least one, e.g. " + axis.name +
                  " = [0.3, 0.7])");
    return std::nullopt;
  }
  std::set<double> seen;
  for (const auto& v : axis.values)
    if (!seen.insert(v.value).second)
      campaign_.warnings.push_back(file_ + ":" + std::to_string(v.origin.line) + ": " + at.key +
                                   ": the value " + number_text(v.value) + " is listed twice");
  return axis;
}

void Parser::read_grid(const toml::table& table, const std::string& path,
                       const std::string& default_name) {
  GridBlock block;
  block.name = default_name;
  block.origin = {line_of(table), path};
  const std::size_t errors = diagnostics_.size();
  for (auto&& [k, node] : table) {
    const std::string key(k.str());
    const Origin at{line_of(node), path + "." + key};
    if (key == "name") {
      if (auto v = string(node, at, "the block's name, used by where = { grid = .. }"))
        block.name = *v;
    } else if (is_axis(key)) {
      if (auto axis = read_axis(node, at)) block.axes.push_back(std::move(*axis));
    } else {
      std::vector<std::string> allowed = kAxes;
      allowed.emplace_back("name");
      unknown_key(at, key, allowed, path);
    }
  }
  const Axis* tau = block.axis("tau");
  const Axis* tau_scaled = block.axis("tau_scaled");
  if (tau && tau_scaled) {
    const Axis* later = tau->origin.line > tau_scaled->origin.line ? tau : tau_scaled;
    const Axis* earlier = later == tau ? tau_scaled : tau;
    error(later->origin,
          "give the torque axis as tau or as tau_scaled, not both (the other form is "
          "on line " +
              std::to_string(earlier->origin.line) + ")");
  }
  if (block.axes.empty() && diagnostics_.size() == errors)
    error(block.origin,
          "empty grid: give at least one axis (nu, mu, gamma_dot, and tau or "
          "tau_scaled) as a list or a range { from, to, count }");
  for (const auto& other : grids_)
    if (other.name == block.name)
      error({block.origin.line, path + ".name"}, "the grid name '" + block.name +
                                                     "' is used twice (line " +
                                                     std::to_string(other.origin.line) + ")");
  block.valid = diagnostics_.size() == errors;
  grids_.push_back(std::move(block));
}

void Parser::read_override(const toml::table& table, std::size_t index) {
  Override o;
  o.index = index;
  const std::string path = "override[" + std::to_string(index) + "]";
  o.origin = {line_of(table), path};
  const std::size_t errors = diagnostics_.size();
  bool have_where = false, have_set = false;
  for (auto&& [k, node] : table) {
    const std::string key(k.str());
    const Origin at{line_of(node), path + "." + key};
    if (key == "where") {
      have_where = true;
      o.where_origin = at;
      const auto* where = this->table(node, at, "conditions, e.g. where = { nu = 0.1 }");
      if (where == nullptr) continue;
      if (where->empty()) error(at, "is empty: give at least one condition, e.g. { nu = 0.1 }");
      for (auto&& [ck, cnode] : *where) {
        Condition c;
        c.key = std::string(ck.str());
        c.origin = {line_of(cnode), at.key + "." + c.key};
        if (c.key == "grid") {
          if (const auto* names = cnode.as_array()) {
            for (const auto& n : *names)
              if (auto v = string(n, c.origin, "a grid block's name")) c.grids.push_back(*v);
          } else if (auto v = string(cnode, c.origin, "a grid block's name or a list of names")) {
            c.grids.push_back(*v);
          }
        } else if (is_axis(c.key)) {
          const std::string allowed =
              "a value, a list of values, or a range { min = .., max = .. }";
          if (const auto* list = cnode.as_array()) {
            for (const auto& v : *list)
              if (auto x = number(v, {line_of(v), c.origin.key}, allowed)) c.values.push_back(*x);
            if (list->empty()) error(c.origin, "the list of values is empty");
          } else if (const auto* range = cnode.as_table()) {
            for (auto&& [rk, rnode] : *range) {
              const std::string rkey(rk.str());
              const Origin rat{line_of(rnode), c.origin.key + "." + rkey};
              if (rkey == "min")
                c.minimum = number(rnode, rat, "inclusive lower bound");
              else if (rkey == "max")
                c.maximum = number(rnode, rat, "inclusive upper bound");
              else
                unknown_key(rat, rkey, {"min", "max"}, "a condition range");
            }
            if (!c.minimum && !c.maximum)
              error(c.origin, "a range condition needs min, max or both");
          } else if (cnode.is_number()) {
            c.values.push_back(*number(cnode, c.origin, allowed));
          } else {
            error(c.origin, "expected " + allowed + ", got " + type_name(cnode));
          }
        } else {
          std::vector<std::string> allowed = kAxes;
          allowed.emplace_back("grid");
          unknown_key(c.origin, c.key, allowed, at.key);
          continue;
        }
        o.where.push_back(std::move(c));
      }
    } else if (key == "set") {
      have_set = true;
      const auto* set = this->table(node, at, "the settings to change, e.g. set = { box = 600 }");
      if (set == nullptr) continue;
      if (set->empty()) error(at, "is empty: give at least one setting, e.g. { box = 600 }");
      o.set = read_settings(*set, at.key, true);
    } else {
      unknown_key(at, key, {"where", "set"}, path);
    }
  }
  if (!have_where) error(o.origin, "needs where = { ... }: the conditions on the grid axes");
  if (!have_set) error(o.origin, "needs set = { ... }: the settings to change");
  o.valid = diagnostics_.size() == errors;
  overrides_.push_back(std::move(o));
}

Origin Parser::origin_of(const Settings& s, const std::string& engine_key) const {
  auto pick = [&](std::initializer_list<const std::optional<Sourced<double>>*> fields,
                  const std::string& name) {
    for (const auto* f : fields)
      if (*f) return (*f)->origin;
    return Origin{scene_origin_.line, "scene." + name};
  };
  if (engine_key == "tau") return pick({&s.tau, &s.tau_scaled}, "tau");
  if (engine_key == "warmup") return pick({&s.warmup_strain, &s.warmup_time}, "warmup_strain");
  if (engine_key == "measure") return pick({&s.measure_strain, &s.measure_time}, "measure_strain");
  for (const auto& d : kDoubleKeys)
    if (engine_key == d.name) return pick({&(s.*d.field)}, d.name);
  for (const auto& u : kUIntKeys)
    if (engine_key == u.name && s.*u.field) return (s.*u.field)->origin;
  if (engine_key == "friction" && s.friction) return s.friction->origin;
  if (engine_key == "initial" && s.initial) return s.initial->origin;
  if (engine_key == "snapshots" && s.record_snapshot_strain) return s.record_snapshot_strain->origin;
  return Origin{scene_origin_.line, "scene." + engine_key};
}

void Parser::build_run(const Settings& s, const Point& point, const GridBlock& block,
                       const std::vector<std::size_t>& applied, std::uint64_t replica) {
  PlannedRun run;
  run.grid = block.name;
  run.overrides = applied;
  auto& spec = run.spec;
  auto& scene = spec.scene;
  auto value = [](const std::optional<Sourced<double>>& f, double fallback) {
    return f ? f->value : fallback;
  };
  try {
    scene.nu = point.nu;
    scene.mu = point.mu;
    scene.gamma_dot = point.gamma_dot;
    spec.torque_form = point.form;
    if (point.form == schema::TorqueForm::tau_scaled) {
      if (!(point.gamma_dot > 0.0))
        throw engine::SceneError("tau",
                                 "tau_scaled = tau/gamma_dot^2 needs gamma_dot > 0, got "
                                 "gamma_dot = " +
                                     number_text(point.gamma_dot) +
                                     " (give the torque as tau instead)");
      // τ̃ = (τ̃/γ̇²) γ̇², rounded to 15 digits so the same torque given as tau is the same run.
      scene.tau = round_significant(point.tau_scaled * point.gamma_dot * point.gamma_dot, 15);
    } else {
      scene.tau = point.tau;
    }
    scene.box = value(s.box, 200.0);
    scene.dt = value(s.dt, 0.01);
    scene.velocity_noise = value(s.velocity_noise, -1.0);
    scene.friction = s.friction ? s.friction->value : engine::FrictionRule::capped;
    scene.seed = run_seed(campaign_.seed, replica);
    spec.replica = replica;
    if (s.initial) {
      if (block.axis("nu") || scene_.nu || s.box)
        throw engine::SceneError("initial", "nu and box come from the initial file: leave them out");
      auto& loaded = initial_states_[s.initial->value];
      if (!loaded) {
        std::filesystem::path file = s.initial->value;
        if (file.is_relative()) file = std::filesystem::path(file_).parent_path() / file;
        try {
          loaded = schema::load_initial_state(file, value(s.overlap_limit, 0.25));
        } catch (const schema::InterchangeError& e) {
          throw engine::SceneError("initial", e.what());
        }
      }
      schema::start_from(spec, loaded);
    }
    double warmup_strain = value(s.warmup_strain, -1.0), warmup_time = value(s.warmup_time, -1.0);
    if (!s.warmup_strain && !s.warmup_time) warmup_strain = 2.0;
    double measure_strain = value(s.measure_strain, -1.0),
           measure_time = value(s.measure_time, -1.0);
    if (!s.measure_strain && !s.measure_time) measure_strain = 5.0;
    engine::validate(scene);
    spec.protocol.warmup_steps = engine::steps_for(warmup_strain, warmup_time, scene, "warmup");
    spec.protocol.measure_steps = engine::steps_for(measure_strain, measure_time, scene, "measure");
    spec.protocol.sample_interval = s.sample_interval ? s.sample_interval->value : 50;
    spec.protocol.gr_interval = s.gr_interval ? s.gr_interval->value : 10;
    spec.protocol.overlap_limit = value(s.overlap_limit, 0.25);
    spec.record.collisions = s.record_collisions ? s.record_collisions->value : false;
    spec.record.samples = s.record_samples ? s.record_samples->value : false;
    spec.record.pair_distribution = s.record_gr ? s.record_gr->value : true;
    if (!spec.record.pair_distribution) spec.protocol.gr_interval = 0;
    spec.snapshot_every = s.record_snapshots ? s.record_snapshots->value : 0;
    if (s.record_snapshot_strain) {
      spec.snapshot_every =
          engine::steps_for(s.record_snapshot_strain->value, -1.0, scene, "snapshots");
      if (spec.snapshot_every == 0)
        throw engine::SceneError("snapshots", "a strain of " +
                                                  number_text(s.record_snapshot_strain->value) +
                                                  " between frames is less than one step");
    }
    const engine::MeasurementOptions defaults;
    spec.measurement.gr_range = value(s.gr_range, defaults.gr_range);
    spec.measurement.gr_bin_width = value(s.gr_bin_width, defaults.gr_bin_width);
    spec.measurement.g0_fit_width = value(s.g0_fit_width, defaults.g0_fit_width);
    spec.measurement.profile_bin_width = value(s.profile_bin_width, defaults.profile_bin_width);
    run.checkpoint_seconds = value(s.checkpoint_seconds, 600.0);
    schema::validate(spec);
  } catch (const engine::SceneError& e) {
    const Origin at = origin_of(s, e.key());
    const auto key = std::make_tuple(at.line, at.key, std::string(e.what()));
    auto it = folded_.find(key);
    if (it != folded_.end()) {
      ++it->second.more;
      return;
    }
    std::string where = "grid point " + point.describe() + " of grid '" + block.name + "'";
    if (campaign_.replicas > 1 || replica > 0) where += ", replica " + std::to_string(replica);
    folded_.emplace(key, Folded{diagnostics_.size()});
    error(at, std::string(e.what()) + " (" + where);  // closed when the folding is known
    return;
  }
  if (engine::is_dense(scene)) dense_nu_.insert(scene.nu);
  const std::string id = run.id();
  if (run_of_id_.count(id)) {
    ++duplicate_points_;
    return;
  }
  run_of_id_.emplace(id, campaign_.runs.size());
  campaign_.runs.push_back(std::move(run));
}

void Parser::expand() {
  for (std::size_t bi = 0; bi < grids_.size(); ++bi) {
    const GridBlock& block = grids_[bi];
    if (!block.valid) continue;
    // Each axis from the block, else the scene's value, in a fixed order (not the file's).
    std::vector<AxisValue> values[4];
    schema::TorqueForm form = schema::TorqueForm::tau;
    bool complete = true;
    const char* names[3] = {"nu", "mu", "gamma_dot"};
    const std::optional<Sourced<double>>* scene_fields[3] = {&scene_.nu, &scene_.mu,
                                                             &scene_.gamma_dot};
    for (int a = 0; a < 3; ++a) {
      if (const Axis* axis = block.axis(names[a])) {
        values[a] = axis->values;
      } else if (*scene_fields[a]) {
        values[a] = {{(*scene_fields[a])->value, (*scene_fields[a])->origin}};
      } else if (a == 0 && scene_.initial) {  // ν comes from the initial file
        values[a] = {{0.0, scene_.initial->origin}};
      } else {
        complete = false;
        // A [scene] value that failed to read has its own error already.
        const std::string scene_key = std::string("scene.") + names[a];
        if (std::any_of(diagnostics_.begin(), diagnostics_.end(),
                        [&](const Diagnostic& d) { return d.key == scene_key; }))
          continue;
        error(block.origin, std::string("no '") + names[a] + "' axis here and no " + names[a] +
                                " in [scene]: every run needs one (" + kDoubleKeys[a].allowed +
                                ")");
      }
    }
    if (const Axis* axis = block.axis("tau")) {
      values[3] = axis->values;
    } else if (const Axis* scaled = block.axis("tau_scaled")) {
      values[3] = scaled->values;
      form = schema::TorqueForm::tau_scaled;
    } else if (scene_.tau_scaled) {
      values[3] = {{scene_.tau_scaled->value, scene_.tau_scaled->origin}};
      form = schema::TorqueForm::tau_scaled;
    } else if (scene_.tau) {
      values[3] = {{scene_.tau->value, scene_.tau->origin}};
    } else {
      values[3] = {{0.0, Origin{scene_origin_.line, "scene.tau"}}};
    }
    if (!complete) continue;
    for (const auto& nu : values[0])
      for (const auto& mu : values[1])
        for (const auto& gamma_dot : values[2])
          for (const auto& torque : values[3]) {
            Settings s = scene_;
            s.nu = Sourced<double>{nu.value, nu.origin};
            s.mu = Sourced<double>{mu.value, mu.origin};
            s.gamma_dot = Sourced<double>{gamma_dot.value, gamma_dot.origin};
            Point p;
            p.nu = nu.value;
            p.mu = mu.value;
            p.gamma_dot = gamma_dot.value;
            p.form = form;
            s.tau.reset();
            s.tau_scaled.reset();
            if (form == schema::TorqueForm::tau) {
              s.tau = Sourced<double>{torque.value, torque.origin};
              p.tau = torque.value;
              p.tau_scaled = gamma_dot.value > 0.0
                                 ? torque.value / (gamma_dot.value * gamma_dot.value)
                                 : std::nan("");
            } else {
              s.tau_scaled = Sourced<double>{torque.value, torque.origin};
              p.tau_scaled = torque.value;
              p.tau = torque.value * gamma_dot.value * gamma_dot.value;
            }
            std::vector<std::size_t> applied;
            for (auto& o : overrides_) {
              if (!o.valid) continue;
              if (!std::all_of(o.where.begin(), o.where.end(),
                               [&](const Condition& c) { return matches(c, p, block.name); }))
                continue;
              merge(s, o.set);
              applied.push_back(o.index);
              ++o.matched;
            }
            const std::uint64_t replicas = s.replicas ? s.replicas->value : campaign_.replicas;
            for (std::uint64_t r = 0; r < replicas; ++r) build_run(s, p, block, applied, r);
          }
  }
}

Campaign Parser::run(std::string_view text) {
  toml::table root;
  try {
    root = toml::parse(text, file_);
  } catch (const toml::parse_error& e) {
    error({e.source().begin.line, ""}, "TOML syntax error: " + std::string(e.description()));
    throw CampaignError(diagnostics_);
  }

  const std::vector<std::string> sections = {"campaign", "scene", "grid", "override"};
  const toml::node* grid_node = nullptr;
  const toml::node* override_node = nullptr;
  for (auto&& [k, node] : root) {
    const std::string key(k.str());
    const Origin at{line_of(node), key};
    if (key == "campaign") {
      if (const auto* t = table(node, at, "[campaign] with name, seed, replicas, description"))
        read_campaign(*t, at.line);
    } else if (key == "scene") {
      if (const auto* t = table(node, at, "[scene] with the defaults of every run")) {
        scene_origin_ = {line_of(node), "scene"};
        scene_ = read_settings(*t, "scene", false);
      }
    } else if (key == "grid") {
      grid_node = &node;
    } else if (key == "override") {
      override_node = &node;
    } else {
      unknown_key(at, key, sections, "the file (top-level tables)");
    }
  }
  if (!have_campaign_)
    error({1, "campaign"}, "missing [campaign] table: at least seed = <integer >= 0>");

  // Grid blocks before overrides, so that where = { grid = .. } can be checked.
  if (grid_node == nullptr) {
    error({1, "grid"}, "empty grid: the file has no [grid] (or [[grid]]) table");
  } else if (const auto* single = grid_node->as_table()) {
    read_grid(*single, "grid", "grid");
  } else if (const auto* blocks = grid_node->as_array(); blocks && blocks->is_array_of_tables()) {
    if (blocks->empty()) error({line_of(*grid_node), "grid"}, "empty grid: no [[grid]] blocks");
    for (std::size_t i = 0; i < blocks->size(); ++i) {
      const std::string path = "grid[" + std::to_string(i + 1) + "]";
      read_grid(*(*blocks)[i].as_table(), path, path);
    }
  } else {
    error({line_of(*grid_node), "grid"},
          "expected a [grid] table or [[grid]] blocks, got " + type_name(*grid_node));
  }
  if (override_node != nullptr) {
    const auto* blocks = override_node->as_array();
    if (blocks == nullptr || !blocks->is_array_of_tables()) {
      error({line_of(*override_node), "override"},
            "expected [[override]] blocks (an array of tables, each with where = {..} and set = "
            "{..}), got " +
                type_name(*override_node));
    } else {
      for (std::size_t i = 0; i < blocks->size(); ++i)
        read_override(*(*blocks)[i].as_table(), i + 1);
    }
  }
  for (auto& o : overrides_)
    for (const auto& c : o.where)
      for (const auto& name : c.grids)
        if (std::none_of(grids_.begin(), grids_.end(),
                         [&](const GridBlock& g) { return g.name == name; })) {
          std::vector<std::string> names;
          for (const auto& g : grids_) names.push_back(g.name);
          std::string message = "no grid block is named '" + name + "'";
          const std::string suggestion = nearest_name(name, names);
          if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
          error(c.origin, message + " (grid names: " + join(names) + ")");
          o.valid = false;
        }

  if (campaign_.name.empty()) {
    campaign_.name = std::filesystem::path(file_).stem().string();
  }
  // Expanded even when [scene] had errors: a key that failed to read keeps its default, and
  // the runs' range errors are worth reporting in the same round.
  {
    expand();
    const bool grids_valid =
        std::all_of(grids_.begin(), grids_.end(), [](const GridBlock& g) { return g.valid; });
    for (const auto& o : overrides_) {
      if (!o.valid || o.matched > 0 || !grids_valid) continue;
      std::string message = "matches no grid point, so it changes nothing (";
      std::vector<std::string> parts;
      for (const auto& c : o.where) {
        if (c.key == "grid") continue;
        std::set<double> present;
        for (const auto& g : grids_) {
          if (const Axis* a = g.axis(c.key))
            for (const auto& v : a->values) present.insert(v.value);
        }
        std::vector<std::string> texts;
        for (double v : present) texts.push_back(number_text(v));
        parts.push_back(c.key +
                        (texts.empty() ? " is not a grid axis" : " in the grid: " + join(texts)));
      }
      error(o.where_origin,
            message + (parts.empty() ? "check the grid names" : join(parts, "; ")) + ")");
    }
  }
  for (auto& [key, folded] : folded_) {
    std::string& message = diagnostics_[folded.diagnostic].message;
    if (folded.more == 1) message += "; 1 more run has the same error";
    if (folded.more > 1)
      message += "; " + std::to_string(folded.more) + " more runs have the same error";
    message += ")";
  }

  if (!diagnostics_.empty()) {
    std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                     [](const Diagnostic& a, const Diagnostic& b) { return a.line < b.line; });
    throw CampaignError(diagnostics_);
  }
  if (campaign_.runs.empty())
    throw CampaignError({Diagnostic{file_, 0, "grid", "empty grid: the campaign has no runs"}});

  for (double nu : dense_nu_)
    campaign_.warnings.push_back("nu = " + number_text(nu) +
                                 " is above 0.85: preparation is slow and the flow may "
                                 "crystallise or band");
  if (duplicate_points_ > 0)
    campaign_.warnings.push_back(std::to_string(duplicate_points_) +
                                 " grid point(s) repeat a run already listed (same parameters, "
                                 "same id): each run is listed once");

  for (const auto& g : grids_) campaign_.grids.push_back(g.name);
  std::map<std::string, std::size_t> grid_index;
  for (std::size_t i = 0; i < campaign_.grids.size(); ++i)
    grid_index.emplace(campaign_.grids[i], i);
  std::stable_sort(
      campaign_.runs.begin(), campaign_.runs.end(), [&](const PlannedRun& a, const PlannedRun& b) {
        const auto& x = a.spec.scene;
        const auto& y = b.spec.scene;
        return std::make_tuple(grid_index[a.grid], x.nu, x.mu, x.gamma_dot, x.tau, a.spec.replica) <
               std::make_tuple(grid_index[b.grid], y.nu, y.mu, y.gamma_dot, y.tau, b.spec.replica);
      });
  return std::move(campaign_);
}

}  // namespace

Campaign parse_campaign(std::string_view text, const std::string& file) {
  Parser parser(file);
  Campaign campaign = parser.run(text);
  campaign.file = file;
  return campaign;
}

Campaign load_campaign(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CampaignError({Diagnostic{file.string(), 0, "", "cannot open the campaign file"}});
  std::ostringstream text;
  text << in.rdbuf();
  return parse_campaign(text.str(), file.string());
}

}  // namespace spinshear::runner
