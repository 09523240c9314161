#include "option_checks.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/schema/numbers.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

// The whole text as a finite number, or nullopt.
std::optional<double> finite_number(const std::string& text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const char* begin = text.data();
  if (begin != end && *begin == '+') ++begin;
  const auto parsed = std::from_chars(begin, end, value);
  if (parsed.ec != std::errc() || parsed.ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace

CLI::Validator finite_range(double lower, double upper) {
  const std::string range =
      "[" + schema::significant(lower, 15) + ", " + schema::significant(upper, 15) + "]";
  return CLI::Validator(
      [lower, upper, range](std::string& text) -> std::string {
        const auto value = finite_number(text);
        if (value && *value >= lower && *value <= upper) return "";
        return "must be a finite number in " + range + ", got '" + text + "'";
      },
      "in " + range);
}

CLI::Validator finite_above(double lower, double upper) {
  const std::string range =
      "(" + schema::significant(lower, 15) + ", " + schema::significant(upper, 15) + "]";
  return CLI::Validator(
      [lower, upper, range](std::string& text) -> std::string {
        const auto value = finite_number(text);
        if (value && *value > lower && *value <= upper) return "";
        return "must be a finite number in " + range + ", got '" + text + "'";
      },
      "in " + range);
}

CLI::Validator count_range(std::uint64_t lower, std::uint64_t upper) {
  const std::string range = "[" + std::to_string(lower) + ", " + std::to_string(upper) + "]";
  return CLI::Validator(
      [lower, upper, range](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto parsed = std::from_chars(text.data(), end, value);
        if (!text.empty() && parsed.ec == std::errc() && parsed.ptr == end && value >= lower &&
            value <= upper)
          return "";
        return "must be a whole number in " + range + ", got '" + text + "'";
      },
      "in " + range);
}

const CLI::Validator non_empty(
    [](std::string& text) -> std::string {
      return text.empty() ? "must not be empty (leave the option out for its default)" : "";
    },
    "");

const CLI::Validator regular_file(
    [](std::string& text) -> std::string {
      struct stat info {};
      if (text.empty()) return "must not be empty: give a file";
      if (::stat(text.c_str(), &info) != 0) return "'" + text + "': no such file";
      if (S_ISDIR(info.st_mode)) return "'" + text + "' is a folder: give a file";
      if (!S_ISREG(info.st_mode))
        return "'" + text + "' is not a regular file (a device, a pipe or a socket): give a file";
      return "";
    },
    "FILE");

const CLI::Validator executable_file(
    [](std::string& text) -> std::string {
      struct stat info {};
      if (text.empty()) return "must not be empty: give the spinshear executable";
      if (::stat(text.c_str(), &info) != 0) return "'" + text + "': no such file";
      if (!S_ISREG(info.st_mode)) return "'" + text + "' is not a file: give an executable";
      if (::access(text.c_str(), X_OK) != 0)
        return "'" + text + "' is not executable (chmod +x, or give another)";
      return "";
    },
    "PROGRAM");

const CLI::Validator file_or_folder(
    [](std::string& text) -> std::string {
      struct stat info {};
      if (text.empty()) return "must not be empty: give a campaign file or its folder";
      if (::stat(text.c_str(), &info) != 0)
        return "'" + text +
               "' does not exist: give a campaign file (CAMPAIGN.toml) or its folder (by "
               "default CAMPAIGN.runs beside the file)";
      if (!S_ISDIR(info.st_mode) && !S_ISREG(info.st_mode))
        return "'" + text +
               "' is not a regular file or a folder (a device, a pipe or a socket): give a "
               "campaign file or its folder";
      return "";
    },
    "FILE|DIR");

const CLI::Validator store_or_folder(
    [](std::string& text) -> std::string {
      struct stat info {};
      if (text.empty()) return "must not be empty: give a store or a campaign folder";
      if (::stat(text.c_str(), &info) != 0)
        return "'" + text +
               "' does not exist: give a run store, a campaign database or a campaign folder";
      if (!S_ISDIR(info.st_mode) && !S_ISREG(info.st_mode))
        return "'" + text +
               "' is not a regular file or a folder (a device, a pipe or a socket): give a run "
               "store, a campaign database or a campaign folder";
      return "";
    },
    "FILE|DIR");

void refuse_escapes(int argc, const char* const* argv) {
  for (int k = 1; k < argc; ++k) {
    const std::string_view text = argv[k];
    const std::optional<unsigned> c = runner::control_character(text, true);
    if (!c) continue;
    // The option it belongs to: "--name=value", or the word before it.
    std::string option = "argument " + std::to_string(k);
    if (text.starts_with("-"))
      option = std::string(text.substr(0, std::min(text.find('='), text.size())));
    else if (k > 1 && std::string_view(argv[k - 1]).starts_with("-"))
      option = argv[k - 1];
    throw UsageError(option +
                     ": holds a control character (an escape or a carriage return, "
                     "byte " +
                     std::to_string(*c) + "): give a value without one");
  }
}

}  // namespace spinshear::apps
