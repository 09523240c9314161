#pragma once
// The checks every command's options share, so that a value is refused by name before anything
// runs (a usage error, exit 2): numbers that must be finite and in a range (CLI::Range lets NaN
// through), whole counts (CLI11 reads "-1" as 2^64 - 1 into an unsigned), names that must not be
// empty (CLI11 takes "" and the command would fall back to its default), and input files that must
// be files (CLI::ExistingFile takes /dev/null and pipes).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace spinshear::apps {

/// A finite number in [lower, upper]; NaN, inf and trailing text are refused.
CLI::Validator finite_range(double lower, double upper);
/// A finite number > lower (open) and <= upper (upper may be infinity: no bound).
CLI::Validator finite_above(double lower, double upper);
/// Decimal digits only, a whole number in [lower, upper] (no sign, no exponent).
CLI::Validator count_range(std::uint64_t lower, std::uint64_t upper);
/// Not empty: an option given as "" is a mistake, not its default.
extern const CLI::Validator non_empty;
/// A file that exists and is a regular file (not a folder, a device or a pipe).
extern const CLI::Validator regular_file;
/// An executable file (not a folder), for a program the command starts.
extern const CLI::Validator executable_file;
/// A file that exists, or a folder that exists: a campaign file or its folder.
extern const CLI::Validator file_or_folder;
/// A regular file (a run store or campaign database) or a folder (a campaign folder, whose run
/// stores a reading command reads: store_arguments.hpp).
extern const CLI::Validator store_or_folder;

/// Throws UsageError when an argument holds a control character other than a line break or a
/// tab (an escape sequence, a carriage return), naming the option it is given to: such a value
/// would be echoed to the terminal, where it recolours or clears the screen. Checked before the
/// arguments are parsed, so that no message, CLI11's own included, prints it raw.
void refuse_escapes(int argc, const char* const* argv);

}  // namespace spinshear::apps
