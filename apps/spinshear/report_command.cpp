// spinshear report cost: what accuracy costs in time, from a campaign that varies one knob at a
// time (campaigns/accuracy.toml). Table on stdout, CSV (and with --plot a picture) in --out,
// and with --markdown the Markdown that docs/accuracy.md is generated from.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "spinshear/analysis/cost_report.hpp"

namespace spinshear::apps {

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::vector<std::string> stores;
  std::string out = "tables";
  std::string markdown;
  std::string machine;
  bool plot = false;
};

std::string this_machine() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpuinfo, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", one core per run";
}

void run_cost_report(const ReportOptions& o) {
  const std::vector<fs::path> files(o.stores.begin(), o.stores.end());
  const analysis::Campaign campaign = analysis::load_campaign(files);
  for (const auto& notice : campaign.notices)
    std::cerr << "spinshear report: note: " << notice << "\n";
  const analysis::CostReport report = analysis::cost_report(campaign);
  const std::string markdown =
      analysis::cost_markdown(report, o.machine.empty() ? this_machine() : o.machine);
  std::cout << markdown;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec)
    throw std::runtime_error("cannot create the output folder " + o.out + ": " + ec.message());
  const fs::path csv = analysis::write_csv(report.table, o.out, campaign.files);
  std::cerr << "spinshear report: wrote " << csv.string() << "\n";
  if (!o.markdown.empty()) {
    std::ofstream out(o.markdown);
    if (!out) throw std::runtime_error("cannot write " + o.markdown);
    out << markdown;
    std::cerr << "spinshear report: wrote " << o.markdown << "\n";
  }
  if (o.plot) {
    try {
      std::cerr << "spinshear report: wrote " << analysis::plot_cost(report, o.out).string()
                << "\n";
    } catch (const std::runtime_error& e) {
      std::cerr << "spinshear report: no picture: " << e.what() << "\n";
    }
  }
}

}  // namespace

void add_report_command(CLI::App& app) {
  CLI::App* report = app.add_subcommand("report", "Reports across runs");
  report->require_subcommand(1);
  auto options = std::make_shared<ReportOptions>();
  CLI::App* cost = report->add_subcommand("cost",
                                          "Error of sigma~+-, g0, beta-bar and |Phi - D|/D against "
                                          "the most accurate setting of each knob, versus cost");
  cost->add_option("stores", options->stores, "run stores or merged campaign databases")
      ->required()
      ->check(CLI::ExistingFile);
  cost->add_option("--out", options->out, "folder for cost.csv and the picture")
      ->capture_default_str();
  cost->add_flag("--plot", options->plot,
                 "also draw the error-versus-seconds picture with gnuplot");
  cost->add_option("--markdown", options->markdown, "also write the Markdown report to this file");
  cost->add_option("--machine", options->machine, "where it was measured (default: this CPU)");
  cost->callback([options]() { run_cost_report(*options); });
}

}  // namespace spinshear::apps
