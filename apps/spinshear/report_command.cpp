// spinshear report cost: what accuracy costs in time, from a campaign that varies one knob at a
// time (campaigns/accuracy.toml). Table on stdout, CSV (and with --plot a picture) in --out,
// and with --markdown the Markdown that docs/accuracy.md is generated from.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/planning/accuracy_model.hpp"
#include "spinshear/planning/cost_report.hpp"
#include "spinshear/schema/output_file.hpp"
#include "store_arguments.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::vector<std::string> stores;
  std::string out = "tables";
  std::string markdown;
  std::string machine;
  std::string write_model;
  std::string model_source;
  bool update_model = false;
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
  const std::vector<fs::path> files = store_files(o.stores);
  // Before anything is read: the files written are never a store, nor one of the stores read.
  std::vector<fs::path> inputs = files;
  if (!o.markdown.empty()) schema::check_output_file(o.markdown, "--markdown", inputs);
  if (!o.write_model.empty()) schema::check_output_file(o.write_model, "--write-model", inputs);
  if (!o.markdown.empty() && !o.write_model.empty()) {
    std::error_code same;
    if (fs::equivalent(o.markdown, o.write_model, same) || o.markdown == o.write_model)
      throw UsageError("--markdown and --write-model name the same file " + o.markdown +
                       ": give two files");
  }
  const analysis::Campaign campaign = analysis::load_campaign(files);
  for (const auto& notice : campaign.notices)
    std::cerr << "spinshear report: note: " << notice << "\n";
  const planning::CostReport report = planning::cost_report(campaign);
  std::string markdown =
      planning::cost_markdown(report, o.machine.empty() ? this_machine() : o.machine);
  // The error laws, when the campaign varies Δt, L and the window of a sheared state.
  const std::string source = files.size() == 1
                                 ? files.front().string()
                                 : std::to_string(files.size()) + " run stores in " +
                                       files.front().parent_path().parent_path().string();
  std::optional<planning::AccuracyModel> model;
  try {
    model = planning::fit_accuracy_model(report, o.model_source.empty() ? source : o.model_source);
    markdown += "\n### Error laws (the accuracy model of plan --tolerance)\n\n" +
                planning::accuracy_model_markdown(*model);
  } catch (const std::invalid_argument&) {
    if (!o.write_model.empty()) throw;
  }
  std::cout << markdown;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec)
    throw std::runtime_error("cannot create the output folder " + o.out + ": " + ec.message());
  const fs::path csv = analysis::write_csv(report.table, o.out, campaign.files);
  std::cerr << "spinshear report: wrote " << csv.string() << "\n";
  if (!o.markdown.empty()) {
    schema::write_output_file(o.markdown, "--markdown", markdown, inputs);
    std::cerr << "spinshear report: wrote " << o.markdown << "\n";
  }
  if (!o.write_model.empty() && o.update_model) {
    // Read before the file is opened for writing: the states not measured here are kept.
    const planning::AccuracyModel old = planning::read_accuracy_model(o.write_model);
    model = planning::update_accuracy_model(old, *model);
  }
  if (!o.write_model.empty()) {
    // The model it updates is an input it may replace; the stores are not.
    schema::write_output_file(o.write_model, "--write-model", planning::accuracy_model_toml(*model),
                              inputs);
    std::cerr << "spinshear report: wrote " << o.write_model << " (" << model->states.size()
              << " states)\n";
  }
  if (o.plot) {
    try {
      std::cerr << "spinshear report: wrote " << planning::plot_cost(report, o.out).string()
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
  CLI::App* cost = report->add_subcommand(
      "cost",
      "Deviation of sigma~+-, p~, Phi~, T~, g0 and beta_eff from "
      "the most accurate setting of each knob, with the replicas' spread, versus CPU cost");
  cost->add_option("stores", options->stores,
                   "run stores, merged campaign databases or campaign folders")
      ->required()
      ->check(store_or_folder);
  cost->add_option("--out", options->out, "folder for cost.csv and the picture")
      ->capture_default_str()
      ->check(non_empty);
  cost->add_flag("--plot", options->plot,
                 "also draw the error-versus-seconds picture with gnuplot");
  cost->add_option("--markdown", options->markdown, "also write the Markdown report to this file")
      ->check(non_empty);
  cost->add_option("--machine", options->machine, "where it was measured (default: this CPU)")
      ->check(non_empty);
  CLI::Option* write_model =
      cost->add_option(
              "--write-model", options->write_model,
              "fit the error laws of every state (dt bias, box bias, statistical error) and "
              "write them to this file, the accuracy model of plan --tolerance "
              "(campaigns/accuracy-model.toml)")
          ->check(non_empty);
  cost->add_flag("--update-model", options->update_model,
                 "with --write-model: replace only the states measured here (same nu, mu, "
                 "torque) in the existing model file and keep its others")
      ->needs(write_model);
  cost->add_option("--model-source", options->model_source,
                   "how the model's header names its source (default: the store file names)")
      ->check(non_empty);
  cost->callback([options]() { run_cost_report(*options); });
}

}  // namespace spinshear::apps
