#pragma once
// Pictures of the figure tables with gnuplot (design.md: analysis owns "figure tables and
// plots"). Each figure is laid out like the study's: symbols with error bars for the
// simulation, lines for theory and fits. The gnuplot script is written next to the picture, with
// its data inline, so that it can be edited and rerun by hand.
#include <filesystem>
#include <optional>
#include <string>

#include "spinshear/analysis/figures.hpp"

namespace spinshear::analysis {

/// The gnuplot executable on PATH, if any.
std::optional<std::filesystem::path> find_gnuplot();

struct Gnuplot {
  std::filesystem::path executable;
  std::string terminal;  ///< "pngcairo" when this gnuplot has it, else "png"
};
/// The gnuplot on PATH and its best PNG terminal; nullopt when gnuplot is not installed or has
/// neither terminal.
std::optional<Gnuplot> detect_gnuplot();

/// The gnuplot script that draws `figure` into `png` with `terminal`. Throws std::invalid_argument
/// for a figure that was skipped (it has no tables).
std::string plot_script(const Figure& figure, const std::filesystem::path& png,
                        const std::string& terminal);

/// Writes `<directory>/figureN.gp` and runs gnuplot on it, which writes `<directory>/figureN.png`;
/// returns the picture's path. Throws std::runtime_error with gnuplot's own message on failure.
std::filesystem::path plot_figure(const Figure& figure, const std::filesystem::path& directory,
                                  const Gnuplot& gnuplot);

}  // namespace spinshear::analysis
