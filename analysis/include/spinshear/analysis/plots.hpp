#pragma once
// Pictures of the figures with gnuplot (architecture.md: analysis owns the figure tables and
// their pictures). The renderer draws any PlotSpec (plot_spec.hpp) and knows nothing about which
// figure it draws: each figure's description builds its own spec from its tables. The gnuplot
// script is written next to the picture with its data inline and a path relative to its own folder,
// so that it can be edited and rerun by hand from there (`gnuplot figureN.gp`).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "spinshear/analysis/figures.hpp"

namespace spinshear::analysis {

enum class PictureFormat { png, pdf, svg };
/// "png", "pdf" or "svg"; nullopt otherwise.
std::optional<PictureFormat> parse_picture_format(std::string_view name);
std::string extension(PictureFormat format);  ///< "png", "pdf", "svg"

/// The gnuplot executable on PATH, if any.
std::optional<std::filesystem::path> find_gnuplot();

struct Gnuplot {
  std::filesystem::path executable;
  std::string terminal;  ///< pngcairo (or png), pdfcairo, svg
  PictureFormat format = PictureFormat::png;
};
/// The gnuplot on PATH with a terminal for `format` (png: pngcairo, else png; pdf: pdfcairo;
/// svg: svg); nullopt when gnuplot is not installed or has no such terminal.
std::optional<Gnuplot> detect_gnuplot(PictureFormat format = PictureFormat::png);

/// The gnuplot script that draws `figure` into `output` (a file name, relative to the folder the
/// script runs in). Throws std::invalid_argument for a figure that was skipped (it has no plot).
std::string plot_script(const Figure& figure, const std::string& output, const Gnuplot& gnuplot);

/// Writes `<directory>/figureN.gp` and runs gnuplot on it from `directory`, which writes
/// `<directory>/figureN.<format>`; returns the picture's path. Throws std::runtime_error with
/// gnuplot's own message on failure.
std::filesystem::path plot_figure(const Figure& figure, const std::filesystem::path& directory,
                                  const Gnuplot& gnuplot);

}  // namespace spinshear::analysis
