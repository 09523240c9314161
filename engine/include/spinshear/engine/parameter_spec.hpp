#pragma once
// The declaration of one engine parameter: its name, unit, default and allowed range. The
// engine validates a scene against these declarations, and the parameter registry outside the
// engine reads them, so that every range is stated once, here and in the law that owns it.
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

namespace spinshear::engine {

struct Bound {
  double value = 0;
  bool open = false;  ///< true: the value itself is not allowed
};

struct ParameterSpec {
  std::string_view name;  ///< the scene key, e.g. "restitution"
  std::string_view unit;  ///< in reduced units, "" when dimensionless
  double default_value = 0;
  std::optional<Bound> lower, upper;
  std::string_view help;

  /// Finite and inside the bounds (NaN and infinities never are).
  constexpr bool allows(double value) const {
    if (!(value - value == 0.0)) return false;  // NaN or infinite
    if (lower && (lower->open ? !(value > lower->value) : !(value >= lower->value))) return false;
    if (upper && (upper->open ? !(value < upper->value) : !(value <= upper->value))) return false;
    return true;
  }
  /// "in (0, 1]", ">= 0", "a finite number", followed by " [unit]".
  std::string allowed() const {
    std::string text;
    if (lower && upper)
      text = "in " + std::string(lower->open ? "(" : "[") + number(lower->value) + ", " +
             number(upper->value) + (upper->open ? ")" : "]");
    else if (lower)
      text = (lower->open ? "> " : ">= ") + number(lower->value);
    else if (upper)
      text = (upper->open ? "< " : "<= ") + number(upper->value);
    else
      text = "a finite number";
    return unit.empty() ? text : text + " [" + std::string(unit) + "]";
  }
  /// "name must be <allowed>, got <value>": the message of every refused value.
  std::string refusal(double value) const {
    return std::string(name) + " must be " + allowed() + ", got " + number(value, 10);
  }

  /// printf's %.<digits>g (std::to_chars: the engine links no formatting library).
  static std::string number(double value, int digits = 5) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    char text[40];
    const auto end =
        std::to_chars(text, text + sizeof text, value, std::chars_format::general, digits).ptr;
    return std::string(text, end);
  }
};

}  // namespace spinshear::engine
