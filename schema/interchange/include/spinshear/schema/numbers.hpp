#pragma once
// Numbers as text: the one formatter of every room above the engine (fmt), for identities,
// files, messages and tables. The engine prints nothing.
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace spinshear::schema {

/// `digits` significant digits as %g writes them ("0.7", "1e-05", "200").
inline std::string significant(double value, int digits) {
  return fmt::format("{:.{}g}", value, digits);
}

/// 17 significant digits: every double told apart, as the canonical text of a run's identity
/// writes it.
inline std::string exact(double value) {
  return significant(value, 17);
}

/// The shortest text that reads back as the same double ("0.1", "1e-05"): files other programs
/// read, and the targets of an error-targeted window.
inline std::string shortest(double value) {
  char text[32];
  const auto printed = std::to_chars(text, text + sizeof text, value);
  return std::string(text, printed.ptr);
}

/// `value` rounded to `digits` significant digits (through its text, so 0.1 × 3 rounded to 15
/// digits is the double 0.3 reads as).
inline double round_significant(double value, int digits) {
  if (value == 0.0 || !std::isfinite(value)) return value;
  return std::strtod(significant(value, digits).c_str(), nullptr);
}

/// `decimals` digits after the point ("0.50").
inline std::string fixed(double value, int decimals) {
  return fmt::format("{:.{}f}", value, decimals);
}

/// "24 GB", "512 MB": a size in bytes (powers of 1024), three significant digits.
inline std::string memory_text(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int unit = 0;
  while (unit < 6 && bytes >= 1024.0) {
    bytes /= 1024.0;
    ++unit;
  }
  if (!std::isfinite(bytes)) return "inf B";
  return significant(bytes, 3) + " " + units[unit];
}

/// "12.3 s", "4.5 min", "2.0 h", "3.1 d": a duration for progress lines and status.
inline std::string duration_text(double seconds) {
  if (seconds < 0) seconds = 0;
  if (seconds < 100.0) return fmt::format("{:.1f} s", seconds);
  if (seconds < 6000.0) return fmt::format("{:.1f} min", seconds / 60.0);
  if (seconds < 2.0 * 86400.0) return fmt::format("{:.1f} h", seconds / 3600.0);
  return fmt::format("{:.1f} d", seconds / 86400.0);
}

}  // namespace spinshear::schema
