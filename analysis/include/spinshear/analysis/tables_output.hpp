#pragma once
// The tables of `spinshear tables` written into a folder as CSV files (and, on request, their
// pictures by gnuplot): the one routine behind the command and spinshear.Campaign.tables(out=)
// (docs/python.md), which differ only in where the lines for the user go.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/plots.hpp"

namespace spinshear::analysis {

struct TablesRequest {
  std::vector<std::filesystem::path> files;    ///< the stores read (campaign folders expanded)
  std::vector<std::filesystem::path> sources;  ///< as the user named them, in the CSV headers
  std::filesystem::path out;                   ///< the folder (created when missing)
  LoadOptions load;
  FigureOptions figures;
  bool plot = false;  ///< also draw each figure with gnuplot
  PictureFormat format = PictureFormat::png;
};

/// What the writing tells as it goes; each may be empty.
struct TablesEvents {
  std::function<void(const std::filesystem::path&, const Table&)> table_written;
  std::function<void(const std::filesystem::path&)> picture_drawn;
  /// A line for the user: notes, warnings, skipped figures, pictures not drawn and why.
  std::function<void(const std::string&)> message;
};

struct TablesReport {
  std::vector<std::filesystem::path> written;  ///< tables, then pictures, in order
  std::size_t figures = 0, figures_written = 0, pictures_drawn = 0, pictures_failed = 0;
};

/// Nothing could be tabulated; `cause` says why (a command reports the first and the last as
/// usage errors: the selection, not the stores, is empty).
class NothingToTabulate : public std::runtime_error {
 public:
  enum class Cause { no_run_satisfies_where, no_complete_run, no_run_in_selection };
  NothingToTabulate(Cause cause, const std::string& message)
      : std::runtime_error(message), cause_(cause) {}
  Cause cause() const { return cause_; }

 private:
  Cause cause_;
};

/// Loads the complete runs of `request.files`, builds the study and every figure, and writes
/// the per-run table and each figure's tables to `request.out` (with `plot`, the pictures too:
/// gnuplot missing, or failing on one figure, is a message, not an error). Throws
/// NothingToTabulate, and whatever the loading throws (schema::StoreError, RunsConditionError).
TablesReport write_tables(const TablesRequest& request, const TablesEvents& events = {});

}  // namespace spinshear::analysis
