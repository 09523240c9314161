// A parameter's values: the allowed range as text, parsing what a user typed, and checking a
// value's type and range (one message for both entry points), and the key table of the docs.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/window_target.hpp"

namespace spinshear::schema {

namespace {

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
      std::string text = "an integer >= " + significant(lower ? lower->value : 0.0, 20);
      if (upper && upper->value >= 9223372036854775808.0)
        text += " and < 2^63";
      else if (upper)
        text += (upper->open ? " and < " : " and <= ") + significant(upper->value, 20);
      return text + unit_text;
    }
    case ParameterType::interval:
      return "an integer >= " + significant(lower ? lower->value : 0.0, 20) + unit_text +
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
  auto show = [](double v) { return significant(v, 5); };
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
  return text + unit_text + (word.empty() ? "" : ", or \"" + word + "\"");
}

std::string Parameter::default_description() const {
  if (!default_text.empty()) return default_text;
  return to_text(default_value);
}

bool same_value(const ParameterValue& a, const ParameterValue& b) {
  const auto* x = std::get_if<double>(&a);
  const auto* y = std::get_if<double>(&b);
  if (x && y && std::isnan(*x) && std::isnan(*y)) return true;
  return a == b;
}

std::string to_text(const ParameterValue& value) {
  if (std::holds_alternative<double>(value)) return significant(std::get<double>(value), 10);
  if (std::holds_alternative<std::uint64_t>(value))
    return std::to_string(std::get<std::uint64_t>(value));
  if (std::holds_alternative<bool>(value)) return std::get<bool>(value) ? "true" : "false";
  if (std::holds_alternative<std::string>(value)) return "'" + std::get<std::string>(value) + "'";
  return "nothing";
}

ParameterValue parse_value(const Parameter& p, std::string_view text) {
  const auto refuse_text = [&p](const std::string& why) { refuse(p, why); };
  if (text.empty()) refuse_text("an empty value");
  const std::string quoted = fmt::format("'{}'", text);
  // A leading '+' as TOML allows it ("+5"); from_chars reads none.
  if (text.size() > 1 && text.front() == '+' && text[1] != '-' && text[1] != '+')
    text.remove_prefix(1);
  switch (p.type) {
    case ParameterType::real: {
      double value = 0;
      const char* end = text.data() + text.size();
      // A parameter that takes a word keeps any text that is no number: check_value says
      // whether it is the word.
      if (!p.word.empty()) {
        const auto number = std::from_chars(text.data(), end, value);
        if (number.ec != std::errc() || number.ptr != end) return std::string(text);
      }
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
      if (const auto* text = std::get_if<std::string>(&value); text != nullptr && !p.word.empty()) {
        if (*text != p.word) refuse(p, to_text(value));
        return;
      }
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
      bool ok = !p.lower || (p.lower->open ? v > p.lower->value : v >= p.lower->value);
      if (p.upper) ok = ok && (p.upper->open ? v < p.upper->value : v <= p.upper->value);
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
