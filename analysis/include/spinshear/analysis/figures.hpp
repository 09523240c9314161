#pragma once
// The figures of physics.md §11 as figures-ready tables and pictures, built from a loaded
// campaign. Each figure is one description (analysis/src/figures/figureN_*.cpp): its number, its
// title, what it needs in terms of the user's data, and one build function from which its
// tables, its skip message, its notes (what it left out and why) and its plot all follow. Every
// table has documented columns (names in the header, units on a comment line, values with their
// errors) and
// comment lines naming the runs that fed it. Columns, units and formulas: docs/analysis.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/plot_spec.hpp"
#include "spinshear/analysis/run_points.hpp"
#include "spinshear/analysis/series_analysis.hpp"

namespace spinshear::analysis {

struct Column {
  std::string name;  ///< e.g. "sigma_plus_tilde"
  std::string unit;  ///< e.g. "1" (dimensionless), "rad", "1/t"
  std::string description;
  std::string header() const { return name + " [" + unit + "]"; }
};

/// A cell: missing (written empty), a number, an integer or a text.
using Cell = std::variant<std::monostate, double, std::int64_t, std::string>;

class Table {
 public:
  Table(std::string name, std::string title) : name_(std::move(name)), title_(std::move(title)) {}

  /// Adds a column.
  Table& column(std::string name, std::string unit, std::string description);
  /// Adds `name` and `name_err` (its standard error).
  Table& column_with_error(const std::string& name, const std::string& unit,
                           const std::string& description);

  /// Starts a new row, all cells missing; set cells by column name.
  Table& row();
  Table& set(std::string_view column, Cell value);
  /// Sets `name` and `name_err` from an estimate (missing when unavailable or not finite).
  Table& set(std::string_view column, const Estimate& value);

  const std::string& name() const { return name_; }  ///< file stem, e.g. "figure6"
  const std::string& title() const { return title_; }
  const std::vector<Column>& columns() const { return columns_; }
  const std::vector<std::vector<Cell>>& rows() const { return rows_; }
  std::size_t index(std::string_view column) const;  ///< throws std::out_of_range
  bool has_column(std::string_view column) const;
  /// The number in a cell (NaN when missing or not numeric).
  double number(std::size_t row, std::string_view column) const;
  const Cell& cell(std::size_t row, std::string_view column) const;

  std::vector<std::string> run_ids;  ///< the runs that fed the table
  std::vector<std::string> notes;    ///< written as comment lines

 private:
  std::string name_, title_;
  std::vector<Column> columns_;
  std::vector<std::vector<Cell>> rows_;
};

struct Figure {
  int number = 0;  ///< physics.md §11; 0 for the per-run table
  std::string title;
  std::vector<Table> tables;
  std::string skipped;  ///< non-empty when not built: what the figure needs and what was found
  std::vector<std::string> notes;  ///< what the figure left out (series, panels) and why
  std::optional<PlotSpec> plot;    ///< the picture of the tables (absent when skipped)
};

struct FigureOptions {
  MatchOptions match;
  double nu_jamming = 0.84;           ///< ν_J of figure 2
  double spin_ratio = 0.5;            ///< ς of the spin model's P(ϑ) (figure 4)
  std::size_t reference_points = 90;  ///< points of the reference curves of figure 4
  /// Only these requested ν (within match.nu_tolerance) and μ; empty: every one the data holds.
  std::vector<double> nu, mu;
  /// Figure 6's theory with each point's own β̄ (its runs' collisions) instead of the series' β̄
  /// pooled over every torque and shear rate (P(ϑ) depends on r).
  bool beta_bar_per_point = false;
};

/// The points, series and series analyses of a campaign, computed once for every figure.
struct Study {
  Study() = default;
  Study(const Study&) = delete;  // points and series point into the study's own vectors
  Study& operator=(const Study&) = delete;
  Study(Study&&) = default;
  Study& operator=(Study&&) = default;

  const Campaign* campaign = nullptr;
  FigureOptions options;
  std::vector<RunRecord> selected_runs;  ///< the campaign's runs inside the --nu / --mu choice
  std::vector<RunPoint> points;
  std::vector<Series> series;
  std::vector<SeriesAnalysis> analyses;  ///< one per series, same order
  std::vector<std::string> notices;      ///< runs left out by the --nu / --mu selection
  /// The runs columns that name a series beyond ν and μ (SeriesAnalysis::named), in the
  /// registry's order.
  std::vector<std::string> named;
  /// The series whose state has every value of `wanted` (ν_requested and μ within the match
  /// tolerances), in the study's order.
  std::vector<const SeriesAnalysis*> series_with(const State& wanted) const;
};
/// Note: the study keeps pointers into itself (move it, never copy it).
Study make_study(const Campaign& campaign, const FigureOptions& options = {});

/// Every complete run, one row each: parameters, Bagnold and raw results with errors, β̄.
Table runs_table(const Study& study);

/// One figure of §11: everything else about it follows from `build`.
struct FigureDescription {
  int number = 0;
  std::string_view title;
  /// What it needs, in terms of the user's data (the start of its skip message).
  std::string_view needs;
  Figure (*build)(const Study&) = nullptr;
};
/// Every figure, in order of number.
const std::vector<FigureDescription>& figure_descriptions();

Figure figure1(const Study& study);  ///< Bagnold collapse σ̃_± vs r, per series with 2+ γ̇
Figure figure2(const Study& study);  ///< g0 vs ν at R = 0; p̃ and g0 vs |ν − ν_J|
Figure figure3(const Study& study);  ///< P(n_int) per series
Figure figure4(const Study& study);  ///< β̄(ϑ), Δβ(ϑ), P(ϑ) with the reference curves
Figure figure5(const Study& study);  ///< β̄ and β_eff ± Δβ per (ν, μ)
Figure figure6(const Study& study);  ///< σ̃_+^(c), σ̃_+^(k), −σ̃_− vs −r with Lun's theory
Figure figure7(const Study& study);  ///< Φ̃ vs −r per torque sweep with the fit and Φ_K
Figure figure8(const Study& study);  ///< σ̃_± vs −r per torque sweep: direct fits and Kanatani
Figure figure9(const Study& study);  ///< |ψ6| and Z vs ν: crystallised or banded states
/// Every figure, in order (skipped ones included, with their message).
std::vector<Figure> build_figures(const Study& study);

/// The CSV text of a table: comment lines ("# ...", with "# units: u1,u2,…" in column order), the
/// header (plain column names, so pandas.read_csv(file, comment='#') reads it), the rows
/// (numbers with 10 significant digits, missing cells empty).
std::string csv_text(const Table& table, const std::vector<std::filesystem::path>& sources);
/// Writes `<directory>/<table name>.csv` and returns its path.
std::filesystem::path write_csv(const Table& table, const std::filesystem::path& directory,
                                const std::vector<std::filesystem::path>& sources);

}  // namespace spinshear::analysis
