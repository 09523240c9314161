// The [[grid]] and [[override]] blocks of a campaign file, and their expansion into runs, each
// resolved with the registry (the campaign reader's parser, campaign_parser.hpp).
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>
#include <variant>

#include "campaign_parser.hpp"

namespace spinshear::runner::campaign_file {

using schema::round_significant;
using schema::significant;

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
  // A range's values are held before the grid is expanded: refuse one beyond the memory limit
  // before allocating it (count = 1e9 would take minutes and gigabytes first).
  const double bytes =
      static_cast<double>(*count) * static_cast<double>(sizeof(AxisValue) + at.key.size());
  if (limit_ > 0 && bytes > limit_) {
    error(at, "count = " + std::to_string(*count) + " values would need about " +
                  schema::memory_text(bytes) +
                  " before the grid is expanded: beyond the limit of " + limit_text());
    return;
  }
  if (logarithmic && !(*from > 0.0 && *to > 0.0)) {
    error(at, "log = true needs from > 0 and to > 0, got from = " + significant(*from, 10) +
                  ", to = " + significant(*to, 10));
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
  const schema::Parameter& p = *schema::find_parameter(axis.name);
  const std::string allowed = allowed_text(p);
  const bool real = p.type == schema::ParameterType::real;
  const std::size_t errors = diagnostics_.size();
  // Each value is read as the parameter's type, as [scene] reads it; its range is checked with
  // every run of the grid (build_run), naming the line of the value.
  auto add = [&](const toml::node& element, const Origin& eat) {
    if (auto v = read_value(p, element, eat)) axis.values.push_back({*v, eat});
  };
  if (const auto* array = node.as_array()) {
    for (const auto& element : *array) add(element, Origin{line_of(element), at.key});
  } else if (const auto* range = node.as_table(); range && real) {
    read_range(*range, at, axis);
  } else if (node.is_table() && p.type == schema::ParameterType::count) {
    error(at, "a range { from, to, count } is for an axis of real numbers; give " + axis.name +
                  " as a list of integers, e.g. " + axis.name + " = [50, 100]");
  } else if (node.is_array() || node.is_table() || !real) {
    add(node, at);
  } else if (node.is_number() || node.is_string()) {  // a word such as "auto", or an error
    add(node, at);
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
  std::set<schema::ParameterValue> seen;
  for (const auto& v : axis.values)
    if (!seen.insert(v.value).second)
      campaign_.warnings.push_back(file_ + ":" + std::to_string(v.origin.line) + ": " + at.key +
                                   ": the value " + schema::to_text(v.value) + " is listed twice");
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
      if (auto v = name(node, at, "the block's name, used by where = { grid = .. }"))
        block.name = *v;
    } else if (is_axis(key)) {
      if (auto axis = read_axis(node, at)) block.axes.push_back(std::move(*axis));
    } else if (const auto* p = schema::find_parameter(key);
               p && in_campaigns(*p) && p->identity_key.empty()) {
      error(at,
            "is not part of a run's identity (runs that differ only in it are one run), so "
            "it cannot be a grid axis; set it in [scene] or in an [[override]]");
    } else {
      std::vector<std::string> allowed = axes();
      allowed.emplace_back("name");
      unknown_key(at, key, allowed, path);
    }
  }
  // Two forms of one quantity (the torque, a window) as axes of one block: name the later one.
  std::map<std::string, std::vector<const Axis*>> forms;
  for (const auto& a : block.axes)
    if (const auto* p = schema::find_parameter(a.name); !p->group.empty())
      forms[p->group].push_back(&a);
  for (const auto& [group, both] : forms) {
    if (both.size() < 2) continue;
    const Axis* later = both[0]->origin.line > both[1]->origin.line ? both[0] : both[1];
    const Axis* earlier = later == both[0] ? both[1] : both[0];
    error(later->origin, "give " + group + " axis as " + both[0]->name + " or as " + both[1]->name +
                             ", not both (the other form is on line " +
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
          const schema::Parameter& p = *schema::find_parameter(c.key);
          const bool numeric =
              p.type == schema::ParameterType::real || p.type == schema::ParameterType::count;
          const std::string allowed =
              numeric ? "a value, a list of values, or a range { min = .., max = .. }"
                      : "a value or a list of values (" + p.allowed() + ")";
          // A number compares as a number whatever its TOML type; a name as the parameter's
          // value (a choice, a table given as text).
          auto value = [&](const toml::node& v, const Origin& vat) {
            if (numeric) {
              if (auto x = number(v, vat, allowed)) c.values.emplace_back(*x);
            } else if (auto x = read_value(p, v, vat)) {
              c.values.push_back(*x);
            }
          };
          if (const auto* list = cnode.as_array()) {
            for (const auto& v : *list) value(v, {line_of(v), c.origin.key});
            if (list->empty()) error(c.origin, "the list of values is empty");
          } else if (const auto* range = cnode.as_table(); range && numeric) {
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
          } else if (cnode.is_number() || !numeric) {
            value(cnode, c.origin);
          } else {
            error(c.origin, "expected " + allowed + ", got " + type_name(cnode));
          }
        } else {
          std::vector<std::string> allowed = axes();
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

Origin Parser::origin_of(const Settings& s, const std::string& key) const {
  if (const auto* v = s.find(key)) return v->origin;
  return Origin{scene_origin_.line, "scene." + key};
}

void Parser::build_run(const Settings& s, const Point& point, const GridBlock& block,
                       const std::vector<std::size_t>& applied, std::uint64_t replica) {
  PlannedRun run;
  run.grid = block.name;
  run.overrides = applied;
  run.blocks = {block.name};
  for (const auto& name : point.other_axes) run.point_axes.emplace_back(name, point.value(name));
  schema::GivenValues given;
  for (const auto& [name, value] : s.values) given[name] = value.value;
  given["seed"] = run_seed(campaign_.seed, replica);
  given["replica"] = replica;
  // Every value that is out of its range, then (when there is none) the whole run.
  std::vector<engine::SceneError> errors = schema::check_values(given);
  if (errors.empty()) {
    try {
      const schema::ResolvedRun resolved = schema::resolve(given, {options_.max_memory_bytes});
      run.spec = resolved.spec;
      run.checkpoint_every_steps = resolved.checkpoint_every_steps;
      run.checkpoint_seconds = resolved.checkpoint_seconds;
    } catch (const engine::SceneError& e) {
      errors.push_back(e);
    }
  }
  for (const auto& e : errors) {
    const Origin at = origin_of(s, e.key());
    const auto key = std::make_tuple(at.line, at.key, std::string(e.what()));
    auto it = folded_.find(key);
    if (it != folded_.end()) {
      ++it->second.more;
      continue;
    }
    std::string where = "grid point " + point.describe() + " of grid '" + block.name + "'";
    if (campaign_.replicas > 1 || replica > 0) where += ", replica " + std::to_string(replica);
    folded_.emplace(key, Folded{diagnostics_.size()});
    error(at, std::string(e.what()) + " (" + where);  // closed when the folding is known
  }
  if (!errors.empty()) return;
  const engine::Scene& scene = run.spec.scene;
  if (engine::is_dense(scene)) dense_nu_.insert(scene.nu);
  const std::string id = run.id();
  if (auto it = run_of_id_.find(id); it != run_of_id_.end()) {
    ++duplicate_points_;
    std::vector<std::string>& blocks = campaign_.runs[it->second].blocks;
    if (std::find(blocks.begin(), blocks.end(), block.name) == blocks.end())
      blocks.push_back(block.name);
    return;
  }
  run_of_id_.emplace(id, campaign_.runs.size());
  campaign_.runs.push_back(std::move(run));
}

void Parser::expand() {
  // The plan's size before it is made: refuse a block whose runs would not fit in memory, and
  // a campaign of more runs than a campaign can hold (planning them alone would take minutes).
  double total = 0;
  for (auto& block : grids_) {
    if (!block.valid) continue;
    const double runs = grid_runs(block, campaign_.replicas, overrides_);
    total += runs;
    const double plan_bytes = runs * kBytesPerPlannedRun;
    if (!(total <= kMaxCampaignRuns)) {
      error(block.origin, "the grid has " + significant(runs, 10) +
                              " runs (grid points x replicas), the campaign " +
                              significant(total, 10) + " so far: beyond the limit of " +
                              significant(kMaxCampaignRuns, 10) +
                              " runs a campaign may hold (each run is a folder, a store and a "
                              "process); split the study into several campaigns");
      block.valid = false;
    } else if (limit_ > 0 && plan_bytes > limit_) {
      error(block.origin, "the grid has " + significant(runs, 10) +
                              " runs (grid points x replicas), a plan of about " +
                              schema::memory_text(plan_bytes) + ": beyond the limit of " +
                              limit_text());
      block.valid = false;
    }
  }
  expand_grid(grids_, scene_, scene_origin_.line, overrides_, campaign_.replicas,
              [this](const GridPoint& g) {
                for (std::uint64_t r = 0; r < g.replicas; ++r)
                  build_run(g.settings, g.point, *g.block, g.overrides, r);
              });
}

}  // namespace spinshear::runner::campaign_file
