#pragma once
// The campaign reader's parser, shared by the files that implement it: campaign_reader.cpp (the
// file, [campaign], [scene] and the values) and campaign_blocks.cpp ([[grid]], [[override]] and
// the expansion into runs). Internal to the runner.
#include <toml++/toml.h>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_grid.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/parameters.hpp"

namespace spinshear::runner::campaign_file {

inline std::uint32_t line_of(const toml::node& node) {
  return node.source().begin.line;
}

inline std::string type_name(const toml::node& node) {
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

inline std::string join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string text;
  for (const auto& item : items) {
    if (!text.empty()) text += separator;
    text += item;
  }
  return text;
}

// The parameters a campaign file may set ([scene] and override sets; not the seed and the
// replica, which the campaign gives every run).
inline bool in_campaigns(const schema::Parameter& p) {
  return p.scope == schema::ParameterScope::everywhere;
}

inline std::string allowed_text(const schema::Parameter& p) {
  return p.help + ", " + p.allowed();
}

class Parser {
 public:
  Parser(std::string file, const CampaignOptions& options)
      : file_(std::move(file)), options_(options) {
    limit_ =
        options_.max_memory_bytes > 0 ? options_.max_memory_bytes : schema::machine_memory_bytes();
  }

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
  /// A string that is printed and written into scripts: no control character (`lines`: line
  /// breaks and tabs are allowed, as in a description).
  std::optional<std::string> name(const toml::node& node, const Origin& at,
                                  const std::string& allowed, bool lines = false);
  std::optional<bool> boolean(const toml::node& node, const Origin& at, const std::string& allowed);
  const toml::table* table(const toml::node& node, const Origin& at, const std::string& allowed);

  void read_campaign(const toml::table& table, std::uint32_t line);
  std::optional<schema::ParameterValue> read_value(const schema::Parameter& p,
                                                   const toml::node& node, const Origin& at);
  Settings read_settings(const toml::table& table, const std::string& path, bool is_override);
  void read_grid(const toml::table& table, const std::string& path,
                 const std::string& default_name);
  std::optional<Axis> read_axis(const toml::node& node, const Origin& at);
  void read_range(const toml::table& range, const Origin& at, Axis& axis);
  void read_override(const toml::table& table, std::size_t index);
  void expand();
  void build_run(const Settings& s, const Point& point, const GridBlock& block,
                 const std::vector<std::size_t>& applied, std::uint64_t replica);
  Origin origin_of(const Settings& s, const std::string& key) const;

  // The memory limit and where it comes from, for messages.
  std::string limit_text() const {
    return schema::memory_text(limit_) +
           (options_.max_memory_bytes > 0 ? " (--max-memory)"
                                          : " (the machine's memory, /proc/meminfo; --max-memory "
                                            "sets another)");
  }

  std::string file_;
  CampaignOptions options_;
  double limit_ = 0;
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
};

}  // namespace spinshear::runner::campaign_file
