// The tables of `spinshear tables` written into a folder (tables_output.hpp).
#include "spinshear/analysis/tables_output.hpp"

#include <exception>
#include <optional>
#include <system_error>

namespace spinshear::analysis {

namespace fs = std::filesystem;

TablesReport write_tables(const TablesRequest& request, const TablesEvents& events) {
  auto tell = [&](const std::string& line) {
    if (events.message) events.message(line);
  };
  const Campaign campaign = load_campaign(request.files, request.load);
  for (const auto& notice : campaign.notices) tell("note: " + notice);
  const std::string& where = request.load.runs_where;
  if (campaign.runs.empty() && !where.empty())
    throw NothingToTabulate(
        NothingToTabulate::Cause::no_run_satisfies_where,
        "no complete run of the store(s) satisfies \"" + where + "\": nothing to tabulate");
  for (const auto& warning : stationarity_warnings(campaign.runs)) tell("warning: " + warning);
  if (campaign.runs.empty())
    throw NothingToTabulate(NothingToTabulate::Cause::no_complete_run,
                            "no complete run in the store(s) given: nothing to tabulate (run or "
                            "finish the campaign first)");

  const Study study = make_study(campaign, request.figures);
  for (const auto& notice : study.notices) tell("note: " + notice);
  if (study.points.empty())
    throw NothingToTabulate(NothingToTabulate::Cause::no_run_in_selection,
                            "no run inside the chosen nu / mu: nothing to tabulate (the notes "
                            "name the runs left out)");

  std::error_code ec;
  fs::create_directories(request.out, ec);
  if (ec)
    throw std::runtime_error("cannot create the output folder " + request.out.string() + ": " +
                             ec.message());
  TablesReport report;
  auto write = [&](const Table& table) {
    const fs::path path = write_csv(table, request.out, request.sources);
    report.written.push_back(path);
    if (events.table_written) events.table_written(path, table);
  };
  tell(std::to_string(campaign.runs.size()) + " complete run(s) in " +
       std::to_string(campaign.files.size()) + " file(s): " + std::to_string(study.points.size()) +
       " parameter point(s), " + std::to_string(study.series.size()) + " (nu, mu) series");
  write(runs_table(study));

  tell("building the figures");
  const std::vector<Figure> figures = build_figures(study);
  report.figures = figures.size();
  for (const auto& figure : figures) {
    if (!figure.skipped.empty()) {
      tell("skipped figure " + std::to_string(figure.number) + ": " + figure.skipped);
      continue;
    }
    ++report.figures_written;
    for (const auto& note : figure.notes)
      tell("figure " + std::to_string(figure.number) + ": " + note);
    for (const auto& table : figure.tables) write(table);
  }
  tell(std::to_string(report.figures_written) + " of " + std::to_string(figures.size()) +
       " figures written to " + request.out.string());

  if (!request.plot) return report;
  const std::string format = extension(request.format);
  const auto gnuplot = detect_gnuplot(request.format);
  if (!gnuplot) {
    tell("--plot: gnuplot with a " + format +
         " terminal (pngcairo or png, pdfcairo, svg) is not installed, so no picture was drawn; "
         "the tables are written. To get the pictures: apt-get install gnuplot-nox, then run "
         "this command again");
    return report;
  }
  for (const auto& figure : figures) {
    if (!figure.skipped.empty()) continue;
    if (!figure.plot || figure.plot->panels.empty()) {
      tell("--plot: no picture of figure " + std::to_string(figure.number) +
           ": none of its series has a panel to draw (its notes above say why); its table is "
           "written");
      continue;
    }
    // A figure gnuplot cannot draw (nothing to plot in one panel, say) is skipped with its
    // message; the other pictures are still drawn, and its table is written either way.
    try {
      const fs::path picture = plot_figure(figure, request.out, *gnuplot);
      report.written.push_back(picture);
      ++report.pictures_drawn;
      if (events.picture_drawn) events.picture_drawn(picture);
    } catch (const std::exception& e) {
      ++report.pictures_failed;
      tell("--plot: no picture of figure " + std::to_string(figure.number) + ": " + e.what());
    }
  }
  if (report.pictures_failed > 0)
    tell("--plot: drew " + std::to_string(report.pictures_drawn) + " pictures; gnuplot failed on " +
         std::to_string(report.pictures_failed) + " figure(s), whose tables are written");
  return report;
}

}  // namespace spinshear::analysis
