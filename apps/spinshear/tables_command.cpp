// spinshear tables: the figures of physics.md §11 as CSV tables (and, with --plot, as PNG, PDF or
// SVG pictures drawn by gnuplot) from one or more run stores, merged campaign databases or
// campaign folders (their run stores, read as they are), by SQL alone. Written files on stdout;
// skipped figures, partial figures and notices on stderr.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"
#include "spinshear/analysis/plots.hpp"
#include "spinshear/engine/scene.hpp"
#include "store_arguments.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

namespace fs = std::filesystem;

struct TablesOptions {
  std::vector<std::string> stores;
  std::string out = "tables";
  bool plot = false;
  std::string format = "png";
  std::vector<double> nu, mu;
  std::string runs_where;
  std::string g0 = "peak";
  bool beta_bar_per_point = false;
  std::size_t theta_bins = 30;
  double nu_tolerance = 0.005;
  double spin_ratio = 0.5;
  double nu_jamming = 0.84;
};

void run_tables(const TablesOptions& o) {
  analysis::LoadOptions load;
  load.theta_bins = o.theta_bins;
  load.runs_where = o.runs_where;
  load.g0 = analysis::parse_contact_estimator(o.g0);
  load.progress = [](const std::string& line) {
    std::cerr << "spinshear tables: " << line << "\n";
  };
  const std::vector<fs::path> files = store_files(o.stores);
  const analysis::Campaign campaign = analysis::load_campaign(files, load);
  for (const auto& notice : campaign.notices)
    std::cerr << "spinshear tables: note: " << notice << "\n";
  if (campaign.runs.empty() && !o.runs_where.empty())
    throw UsageError("--runs \"" + o.runs_where +
                     "\": no complete run of the store(s) satisfies it: nothing to tabulate");
  for (const auto& warning : analysis::stationarity_warnings(campaign.runs))
    std::cerr << "spinshear tables: warning: " << warning << "\n";
  if (campaign.runs.empty())
    throw std::runtime_error(
        "no complete run in the store(s) given: nothing to tabulate (run or "
        "finish the campaign first)");

  analysis::FigureOptions options;
  options.match.nu_tolerance = o.nu_tolerance;
  options.spin_ratio = o.spin_ratio;
  options.nu_jamming = o.nu_jamming;
  options.nu = o.nu;
  options.mu = o.mu;
  options.beta_bar_per_point = o.beta_bar_per_point;
  const analysis::Study study = analysis::make_study(campaign, options);
  for (const auto& notice : study.notices)
    std::cerr << "spinshear tables: note: " << notice << "\n";
  if (study.points.empty())
    throw UsageError(
        "no run inside the chosen --nu / --mu: nothing to tabulate (the notes "
        "above name the runs left out)");
  const auto format = analysis::parse_picture_format(o.format);
  if (!format) throw std::runtime_error("--format " + o.format + ": allowed are png, pdf, svg");

  const fs::path out = o.out;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec)
    throw std::runtime_error("cannot create the output folder " + out.string() + ": " +
                             ec.message());

  // The sources as given: a campaign folder as itself, not as its hundred run stores.
  const std::vector<fs::path> sources(o.stores.begin(), o.stores.end());
  auto report = [&](const analysis::Table& table) {
    const fs::path path = analysis::write_csv(table, out, sources);
    std::cout << "wrote " << path.string() << " (" << table.rows().size() << " rows, "
              << table.run_ids.size() << " runs)\n";
  };
  std::cerr << "spinshear tables: " << campaign.runs.size() << " complete run(s) in "
            << campaign.files.size() << " file(s): " << study.points.size()
            << " parameter point(s), " << study.series.size() << " (nu, mu) series\n";
  report(analysis::runs_table(study));

  std::cerr << "spinshear tables: building the figures\n";
  const std::vector<analysis::Figure> figures = analysis::build_figures(study);
  std::size_t written = 0;
  for (const auto& figure : figures) {
    if (!figure.skipped.empty()) {
      std::cerr << "spinshear tables: skipped figure " << figure.number << ": " << figure.skipped
                << "\n";
      continue;
    }
    ++written;
    for (const auto& note : figure.notes)
      std::cerr << "spinshear tables: figure " << figure.number << ": " << note << "\n";
    for (const auto& table : figure.tables) report(table);
  }
  std::cerr << "spinshear tables: " << written << " of " << figures.size() << " figures written to "
            << out.string() << "\n";

  if (!o.plot) return;
  const auto gnuplot = analysis::detect_gnuplot(*format);
  if (!gnuplot) {
    std::cerr << "spinshear tables: --plot: gnuplot with a " << o.format
              << " terminal (pngcairo or png, pdfcairo, svg) is not installed, so no picture was "
                 "drawn; the tables are written. To get the pictures: apt-get install "
                 "gnuplot-nox, then run this command again\n";
    return;
  }
  std::size_t drawn = 0, failed = 0;
  for (const auto& figure : figures) {
    if (!figure.skipped.empty()) continue;
    if (!figure.plot || figure.plot->panels.empty()) {
      std::cerr << "spinshear tables: --plot: no picture of figure " << figure.number
                << ": none of its series has a panel to draw (its notes above say why); its "
                   "table is written\n";
      continue;
    }
    // A figure gnuplot cannot draw (nothing to plot in one panel, say) is skipped with its
    // message; the other pictures are still drawn, and its table is written either way.
    try {
      const fs::path picture = analysis::plot_figure(figure, out, *gnuplot);
      std::cout << "wrote " << picture.string() << "\n";
      ++drawn;
    } catch (const std::exception& e) {
      ++failed;
      std::cerr << "spinshear tables: --plot: no picture of figure " << figure.number << ": "
                << e.what() << "\n";
    }
  }
  if (failed > 0)
    std::cerr << "spinshear tables: --plot: drew " << drawn << " pictures; gnuplot failed on "
              << failed << " figure(s), whose tables are written\n";
}

}  // namespace

void add_tables_command(CLI::App& app) {
  auto o = std::make_shared<TablesOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tables",
      "Write the figures of physics.md §11 as CSV tables from run stores or campaign databases, "
      "built from every (nu, mu) series they hold, without re-simulating; --plot also draws "
      "them with gnuplot");
  cmd->add_option("DB", o->stores,
                  "run store(s), merged campaign database(s) (SQLite) or campaign folder(s), "
                  "whose run stores are read as they are")
      ->required()
      ->check(store_or_folder);
  cmd->add_option("--out", o->out, "folder for the tables (created when missing)")
      ->capture_default_str()
      ->check(non_empty);
  cmd->add_flag("--plot", o->plot,
                "also draw each figure as figureN.<format> with gnuplot (script figureN.gp)");
  cmd->add_option("--format", o->format, "picture format of --plot: png, pdf or svg")
      ->capture_default_str()
      ->check(CLI::IsMember({"png", "pdf", "svg"}));
  cmd->add_option("--nu", o->nu,
                  "only the series of these requested nu (within --nu-tolerance); default all")
      ->delimiter(',')
      ->check(finite_range(0.0, 1.0));
  cmd->add_option("--mu", o->mu, "only the series of these mu; default all")
      ->delimiter(',')
      ->check(finite_range(0.0, 1e6));
  cmd->add_option("--runs", o->runs_where,
                  "only the runs that satisfy this SQL condition on the runs table, e.g. "
                  "\"box = 200 AND replica < 2\"")
      ->check(non_empty);
  cmd->add_option("--g0", o->g0,
                  "the contact value of the theory and the figures: peak (its window follows "
                  "the contact peak) or fit (the fixed window g0_fit_width, as spinshear before "
                  "schema version 7)")
      ->capture_default_str()
      ->check(CLI::IsMember({"peak", "fit"}));
  cmd->add_flag(
      "--beta-bar-per-point", o->beta_bar_per_point,
      "figure 6: theory with each point's own beta_bar instead of the series' pooled one");
  cmd->add_option("--theta-bins", o->theta_bins, "impact-angle bins over [0, pi/2] (figure 4)")
      ->capture_default_str()
      ->check(count_range(1, 3600));
  cmd->add_option("--nu-tolerance", o->nu_tolerance,
                  "runs match a figure's nu when |nu_requested - nu| <= this")
      ->capture_default_str()
      ->check(finite_range(0.0, 0.1));
  cmd->add_option("--spin-ratio", o->spin_ratio,
                  "spin model's sigma = 2 a w / c for P(theta), in (-1, 1)")
      ->capture_default_str()
      ->check(finite_range(-0.999, 0.999));
  cmd->add_option("--nu-jamming", o->nu_jamming, "nu_J of figure 2")
      ->capture_default_str()
      ->check(finite_range(0.0, engine::kClosePacking));
  cmd->callback([o]() { run_tables(*o); });
}

}  // namespace spinshear::apps
