// The campaign reader: parse with toml++, check every key against the parameter registry and
// the reference of docs/campaigns.md, expand the grid (campaign_blocks.cpp, campaign_grid.cpp)
// and resolve every run with the registry. All problems are collected and thrown together.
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
#include "spinshear/runner/campaign_dir.hpp"

namespace spinshear::runner {

namespace campaign_file {

using schema::significant;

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

std::optional<std::string> Parser::name(const toml::node& node, const Origin& at,
                                        const std::string& allowed, bool lines) {
  std::optional<std::string> text = string(node, at, allowed);
  if (!text) return text;
  // It is printed to terminals and written into job scripts: an escape would recolour or clear
  // the terminal, a line break start a command of its own.
  if (control_character(*text, lines)) {
    error(at, std::string("holds a control character (") +
                  (lines ? "an escape or a carriage return" : "a line break, a tab or an escape") +
                  "): '" + printable(*text) + "'; give it without (" + allowed + ")");
    return std::nullopt;
  }
  return text;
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
  const std::vector<std::string> allowed = {"name", "description", "seed", "replicas", "merge"};
  for (auto&& [k, node] : table) {
    const std::string key(k.str());
    const Origin at{line_of(node), "campaign." + key};
    if (key == "name") {
      if (auto v = name(node, at, "the campaign's name; it does not change any run"))
        campaign_.name = *v;
    } else if (key == "description") {
      if (auto v = name(node, at, "free text", true)) campaign_.description = *v;
    } else if (key == "seed") {
      if (auto v = unsigned_integer(node, at, 0, "an integer >= 0")) {
        campaign_.seed = *v;
        have_seed_ = true;
      }
    } else if (key == "replicas") {
      if (auto v = unsigned_integer(node, at, 1, "an integer >= 1")) campaign_.replicas = *v;
    } else if (key == "merge") {
      if (auto v = boolean(node, at, "whether `run` merges the run stores")) campaign_.merge = *v;
    } else {
      unknown_key(at, key, allowed, "[campaign]");
    }
  }
  if (!have_seed_ && std::none_of(diagnostics_.begin(), diagnostics_.end(),
                                  [](const Diagnostic& d) { return d.key == "campaign.seed"; }))
    error({line, "campaign.seed"},
          "missing: every run's seed derives from it (an integer >= 0, e.g. seed = 1)");
}

// A value of the parameter's type; its range is checked with the whole run (resolve).
std::optional<schema::ParameterValue> Parser::read_value(const schema::Parameter& p,
                                                         const toml::node& node, const Origin& at) {
  const std::string what = allowed_text(p);
  std::optional<schema::ParameterValue> value;
  switch (p.type) {
    case schema::ParameterType::real:
      // A word in place of a number (warmup_strain = "auto"): the text is checked with the
      // run, as simulate checks it.
      if (const auto* text = node.as_string(); text && !p.word.empty())
        value = text->get();
      else if (auto v = number(node, at, what))
        value = *v;
      break;
    case schema::ParameterType::count:
      if (auto v = unsigned_integer(node, at, 0, what)) value = *v;
      break;
    case schema::ParameterType::flag:
      if (auto v = boolean(node, at, what)) value = *v;
      break;
    case schema::ParameterType::choice:
      if (auto v = string(node, at, what)) value = *v;
      break;
    case schema::ParameterType::interval:  // an integer is steps, a float a strain
      if (node.is_floating_point()) {
        value = node.as_floating_point()->get();
      } else if (node.is_integer()) {
        if (auto v = unsigned_integer(node, at, 0, what)) value = *v;
      } else {
        error(at, "expected an integer or a number (" + what + "), got " + type_name(node));
      }
      break;
    case schema::ParameterType::path:  // relative to the campaign file
      if (auto v = string(node, at, what)) {
        std::filesystem::path file = *v;
        if (!v->empty() && file.is_relative())
          file = std::filesystem::path(file_).parent_path() / file;
        value = file.string();
      }
      break;
    case schema::ParameterType::table:  // { kind = "bidisperse", ratio = 1.4 }: as text
      if (node.is_string()) {           // or the text itself, "bidisperse,ratio=1.4"
        value = node.as_string()->get();
      } else if (const auto* entries =
                     this->table(node, at, "{ kind = \"...\", key = number, ... }")) {
        std::string text;
        bool fine = true;
        for (auto&& [name, entry] : *entries) {
          const Origin entry_at{line_of(entry), at.key};
          std::string item;
          if (name.str() == "kind") {
            if (auto v = string(entry, entry_at, what)) item = "kind=" + *v;
          } else if (auto v = number(entry, entry_at, what)) {
            item = std::string(name.str()) + "=" + fmt::format("{}", *v);
          }
          if (item.empty()) fine = false;
          text += (text.empty() ? "" : ",") + item;
        }
        if (fine) value = text;
      }
      break;
    case schema::ParameterType::fractions:  // { sigma_plus = 0.02, ... }: checked as text
      if (const auto* entries =
              this->table(node, at, "{ observable = relative standard error, ... }")) {
        schema::TargetErrors targets;
        bool numbers = true;
        for (auto&& [name, entry] : *entries) {
          const Origin entry_at{line_of(entry), at.key};  // errors name target_error
          if (auto v = number(entry, entry_at, what))
            targets[std::string(name.str())] = *v;
          else
            numbers = false;
        }
        if (numbers) value = schema::target_text(targets);
      }
      break;
  }
  return value;
}

Settings Parser::read_settings(const toml::table& table, const std::string& path,
                               bool is_override) {
  Settings s;
  std::vector<std::string> allowed;
  for (const auto& p : schema::parameters()) {
    if (!in_campaigns(p) || (is_override && p.axis)) continue;
    const std::string top = p.name.substr(0, p.name.find('.'));
    if (std::find(allowed.begin(), allowed.end(), top) == allowed.end()) allowed.push_back(top);
  }
  if (is_override) allowed.emplace_back("replicas");
  const std::string where = is_override ? path : "[" + path + "]";
  auto set_value = [&](const schema::Parameter& p, const toml::node& node, const Origin& at) {
    if (auto value = read_value(p, node, at))
      s.values[p.name] = Sourced<schema::ParameterValue>{*value, at};
  };

  for (auto&& [k, node] : table) {
    const std::string key(k.str());
    const Origin at{line_of(node), path + "." + key};
    if (is_override && is_point_coordinate(key)) {
      error(at,
            "is a grid axis and an override cannot set it; give these runs their own [[grid]] "
            "block (an override may set: " +
                join(allowed) + ")");
      continue;
    }
    if (key == "replicas") {
      if (!is_override)
        error(at, "belongs in [campaign] (an [[override]] may also set it)");
      else if (auto v = unsigned_integer(node, at, 1, "independent repetitions, an integer >= 1"))
        s.replicas = Sourced<std::uint64_t>{*v, at};
      continue;
    }
    if (key == "record") {
      const auto* record =
          this->table(node, at,
                      "{ collisions = bool, samples = bool, gr = bool, snapshots = steps or "
                      "strain }");
      if (record == nullptr) continue;
      std::vector<std::string> record_keys;
      for (const auto& p : schema::parameters())
        if (p.name.starts_with("record.")) record_keys.push_back(p.name.substr(7));
      for (auto&& [rk, rnode] : *record) {
        const std::string rkey(rk.str());
        const Origin rat{line_of(rnode), at.key + "." + rkey};
        if (const auto* p = schema::find_parameter("record." + rkey))
          set_value(*p, rnode, rat);
        else
          unknown_key(rat, rkey, record_keys, at.key);
      }
      continue;
    }
    const schema::Parameter* p = schema::find_parameter(key);
    if (p == nullptr || !in_campaigns(*p) || key.starts_with("record.")) {
      unknown_key(at, key, allowed, where);
      continue;
    }
    set_value(*p, node, at);
  }
  // Two forms of one quantity in the same table: name the later one.
  std::map<std::string, std::vector<std::string>> forms;
  for (const auto& p : schema::parameters())
    if (!p.group.empty() && s.values.contains(p.name)) forms[p.group].push_back(p.name);
  for (const auto& [group, names] : forms) {
    if (names.size() < 2) continue;
    const Origin& a = s.values[names[0]].origin;
    const Origin& b = s.values[names[1]].origin;
    const Origin& later = a.line > b.line ? a : b;
    const Origin& earlier = a.line > b.line ? b : a;
    error(later, "give " + group + " as " + names[0] + " or as " + names[1] +
                     ", not both (the other form is on line " + std::to_string(earlier.line) + ")");
  }
  return s;
}

// The key a "key = value" line of the file sets, qualified by the [section] above it, so that a
// value TOML itself refuses (an integer beyond 64 bits, say) is still named by its key.
std::string key_at_line(std::string_view text, std::size_t line) {
  std::string section, key;
  std::size_t number = 0, begin = 0;
  while (begin <= text.size() && ++number <= line) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    std::string_view content = text.substr(begin, end - begin);
    content.remove_prefix(std::min(content.find_first_not_of(" \t"), content.size()));
    if (content.starts_with('[')) {
      const std::size_t close = content.find(']');
      section = std::string(content.substr(1, close == std::string_view::npos ? 0 : close - 1));
      section.erase(0, section.find_first_not_of('['));
    } else if (number == line) {
      const std::size_t equals = content.find('=');
      if (equals != std::string_view::npos) {
        std::string_view name = content.substr(0, equals);
        name.remove_suffix(name.size() - std::min(name.find_last_not_of(" \t") + 1, name.size()));
        key = std::string(name);
      }
    }
    begin = end + 1;
  }
  if (key.empty()) return "";
  return section.empty() ? key : section + "." + key;
}

Campaign Parser::run(std::string_view text) {
  toml::table root;
  try {
    root = toml::parse(text, file_);
  } catch (const toml::parse_error& e) {
    const auto line = e.source().begin.line;
    error({line, key_at_line(text, line)}, "TOML syntax error: " + std::string(e.description()));
    throw CampaignError(diagnostics_);
  }

  const std::vector<std::string> sections = {"campaign", "scene", "grid", "override"};
  const toml::node* grid_node = nullptr;
  const toml::node* override_node = nullptr;
  for (auto&& [k, node] : root) {
    const std::string key(k.str());
    const Origin at{line_of(node), key};
    if (key == "campaign") {
      if (const auto* t =
              table(node, at, "[campaign] with name, seed, replicas, description, merge"))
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
    // Printed and written into scripts: a file name's control characters are written out.
    campaign_.name = printable(std::filesystem::path(file_).stem().string());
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
        std::set<schema::ParameterValue> present;
        for (const auto& g : grids_) {
          if (const Axis* a = g.axis(c.key))
            for (const auto& v : a->values) present.insert(v.value);
        }
        std::vector<std::string> texts;
        for (const auto& v : present) texts.push_back(schema::to_text(v));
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
    campaign_.warnings.push_back("nu = " + significant(nu, 10) +
                                 " is above 0.85: preparation is slow and the flow may "
                                 "crystallise or band");
  if (duplicate_points_ > 0)
    campaign_.warnings.push_back(std::to_string(duplicate_points_) +
                                 " grid point(s) repeat a run already listed (same parameters, "
                                 "same id): each run is listed once");

  for (const auto& g : grids_) campaign_.grids.push_back(g.name);
  for (const auto& name : axes())
    if (!is_point_coordinate(name) &&
        std::any_of(grids_.begin(), grids_.end(), [&](const GridBlock& g) { return g.axis(name); }))
      campaign_.other_axes.push_back(name);
  std::map<std::string, std::size_t> grid_index;
  for (std::size_t i = 0; i < campaign_.grids.size(); ++i)
    grid_index.emplace(campaign_.grids[i], i);
  // The grid's order: block, ν, μ, γ̇, τ̃, the other axes (by their stored values), replica.
  std::vector<const schema::Parameter*> others;
  for (const auto& name : campaign_.other_axes)
    if (const auto* p = schema::find_parameter(name); p->stored) others.push_back(p);
  auto other_values = [&others](const schema::RunSpec& spec) {
    std::vector<schema::ParameterValue> v;
    for (const auto* p : others) v.push_back(p->stored(spec));
    return v;
  };
  std::stable_sort(
      campaign_.runs.begin(), campaign_.runs.end(), [&](const PlannedRun& a, const PlannedRun& b) {
        const auto& x = a.spec.scene;
        const auto& y = b.spec.scene;
        const auto first = std::make_tuple(grid_index[a.grid], x.nu, x.mu, x.gamma_dot, x.tau);
        const auto second = std::make_tuple(grid_index[b.grid], y.nu, y.mu, y.gamma_dot, y.tau);
        if (first != second) return first < second;
        const auto ra = other_values(a.spec), rb = other_values(b.spec);
        if (ra != rb) return ra < rb;
        return a.spec.replica < b.spec.replica;
      });
  return std::move(campaign_);
}

}  // namespace campaign_file

Campaign parse_campaign(std::string_view text, const std::string& file,
                        const CampaignOptions& options) {
  campaign_file::Parser parser(file, options);
  Campaign campaign = parser.run(text);
  campaign.file = file;
  return campaign;
}

Campaign load_campaign(const std::filesystem::path& file, const CampaignOptions& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CampaignError({Diagnostic{file.string(), 0, "", "cannot open the campaign file"}});
  std::ostringstream text;
  text << in.rdbuf();
  return parse_campaign(text.str(), file.string(), options);
}

}  // namespace spinshear::runner
