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
#include "spinshear/analysis/tables_output.hpp"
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
  const auto format = analysis::parse_picture_format(o.format);
  if (!format) throw std::runtime_error("--format " + o.format + ": allowed are png, pdf, svg");
  analysis::TablesRequest request;
  request.load.theta_bins = o.theta_bins;
  request.load.runs_where = o.runs_where;
  request.load.g0 = analysis::parse_contact_estimator(o.g0);
  request.load.progress = [](const std::string& line) {
    std::cerr << "spinshear tables: " << line << "\n";
  };
  request.files = store_files(o.stores);
  // The sources as given: a campaign folder as itself, not as its hundred run stores.
  request.sources.assign(o.stores.begin(), o.stores.end());
  request.out = o.out;
  request.figures.match.nu_tolerance = o.nu_tolerance;
  request.figures.spin_ratio = o.spin_ratio;
  request.figures.nu_jamming = o.nu_jamming;
  request.figures.nu = o.nu;
  request.figures.mu = o.mu;
  request.figures.beta_bar_per_point = o.beta_bar_per_point;
  request.plot = o.plot;
  request.format = *format;

  analysis::TablesEvents events;
  events.message = [](const std::string& line) {
    std::cerr << "spinshear tables: " << line << "\n";
  };
  events.table_written = [](const fs::path& path, const analysis::Table& table) {
    std::cout << "wrote " << path.string() << " (" << table.rows().size() << " rows, "
              << table.run_ids.size() << " runs)\n";
  };
  events.picture_drawn = [](const fs::path& path) {
    std::cout << "wrote " << path.string() << "\n";
  };
  try {
    analysis::write_tables(request, events);
  } catch (const analysis::NothingToTabulate& e) {
    using Cause = analysis::NothingToTabulate::Cause;
    if (e.cause() == Cause::no_run_satisfies_where)
      throw UsageError("--runs \"" + o.runs_where +
                       "\": no complete run of the store(s) satisfies it: nothing to tabulate");
    if (e.cause() == Cause::no_run_in_selection)
      throw UsageError(
          "no run inside the chosen --nu / --mu: nothing to tabulate (the notes "
          "above name the runs left out)");
    throw;
  }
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
