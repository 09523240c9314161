// spinshear export: frames of a stored run as files other programs read (LAMMPS data and dump
// files, extended XYZ for OVITO and ASE).
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/output_file.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/snapshot_store.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

struct ExportOptions {
  std::string store, run, frames = "last", format, out;
  bool list = false;
};

const schema::StoredRun& find_run(const std::vector<schema::StoredRun>& runs,
                                  const ExportOptions& o) {
  if (runs.empty()) throw UsageError(o.store + ": the store holds no run");
  if (o.run.empty()) {
    if (runs.size() == 1) return runs.front();
    throw UsageError(o.store + " holds " + std::to_string(runs.size()) +
                     " runs: choose one with --run ID (spinshear status, or SELECT run_id "
                     "FROM runs)");
  }
  const schema::StoredRun* found = nullptr;
  for (const auto& r : runs)
    if (r.run_id.compare(0, o.run.size(), o.run) == 0) {
      if (found != nullptr)
        throw UsageError("--run " + o.run + " matches more than one run of " + o.store +
                         ": give more digits");
      found = &r;
    }
  if (found == nullptr) throw UsageError("--run " + o.run + ": no such run in " + o.store);
  return *found;
}

// --frames last | all | a comma-separated list of steps and step ranges FIRST-LAST.
std::vector<schema::Frame> select_frames(const std::vector<schema::Frame>& frames,
                                         const std::string& selection, const std::string& run_id) {
  if (frames.empty())
    throw UsageError("run " + run_id +
                     " has no frames (an unfinished run has none unless "
                     "it records snapshots)");
  if (selection == "last") return {frames.back()};
  if (selection == "all") return frames;
  std::vector<schema::Frame> chosen;
  std::istringstream items(selection);
  for (std::string item; std::getline(items, item, ',');) {
    std::uint64_t first = 0, last = 0;
    try {
      std::size_t used = 0;
      const auto dash = item.find('-');
      first = std::stoull(item.substr(0, dash), &used);
      if (used != dash && dash != std::string::npos) throw std::invalid_argument(item);
      last = dash == std::string::npos ? first : std::stoull(item.substr(dash + 1), &used);
      if (item.empty() || item[0] == '-') throw std::invalid_argument(item);
    } catch (const std::logic_error&) {
      throw UsageError("--frames: '" + item +
                       "' is not a step or a range FIRST-LAST: give last, all, or steps "
                       "such as 1000,2000-5000");
    }
    bool any = false;
    for (const auto& f : frames)
      if (f.step >= first && f.step <= last) {
        any = true;
        if (std::none_of(chosen.begin(), chosen.end(),
                         [&](const schema::Frame& c) { return c.step == f.step; }))
          chosen.push_back(f);
      }
    if (!any) {
      std::string steps;
      for (const auto& f : frames) steps += (steps.empty() ? "" : ", ") + std::to_string(f.step);
      throw UsageError("--frames: run " + run_id + " has no frame at '" + item +
                       "'; its frames are at steps " + steps);
    }
  }
  std::sort(chosen.begin(), chosen.end(),
            [](const schema::Frame& a, const schema::Frame& b) { return a.step < b.step; });
  return chosen;
}

// A campaign folder as the store of its run --run names (an id or a unique prefix; any run
// when the folder holds one), with --run then the run's full id.
ExportOptions in_store_of_run(ExportOptions o) {
  std::error_code ec;
  if (!std::filesystem::is_directory(o.store, ec)) return o;
  std::optional<runner::CampaignDir> folder;
  try {
    folder.emplace(o.store);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());  // a folder that is no campaign folder
  }
  const runner::CampaignDir& dir = *folder;
  std::vector<std::string> ids;
  for (const std::string& id : dir.run_ids())
    if (id.compare(0, o.run.size(), o.run) == 0) ids.push_back(id);
  if (ids.empty())
    throw UsageError(o.run.empty() ? o.store + ": the campaign folder holds no run"
                                   : "--run " + o.run + ": no such run in " + o.store);
  if (ids.size() > 1)
    throw UsageError(o.run.empty()
                         ? o.store + " holds " + std::to_string(ids.size()) +
                               " runs: choose one with --run ID (spinshear status " + o.store + ")"
                         : "--run " + o.run + " matches " + std::to_string(ids.size()) +
                               " runs of " + o.store + ": give more of the id");
  o.run = ids.front();
  if (std::filesystem::exists(dir.store(o.run), ec)) {
    o.store = dir.store(o.run).string();
  } else if (const auto database = dir.pruned_database(o.run)) {
    o.store = database->string();
  } else {
    throw std::runtime_error("run " + o.run + " of " + dir.root().string() +
                             " has no store yet (it has not started)");
  }
  return o;
}

void run_export(const ExportOptions& given) {
  if (!given.list && (given.format.empty() || given.out.empty()))
    throw UsageError(
        std::string("export needs ") +
        (given.format.empty() ? "--format (lammps-data, lammps-dump or extxyz)" : "--out FILE") +
        " (or --list)");
  const ExportOptions o = in_store_of_run(given);
  // Before the store is opened: a store, an input, a folder or a device is never written.
  if (!o.list) schema::check_output_file(o.out, "--out", {o.store});
  schema::Store store(o.store, {.read_only = true, .create = false});
  const std::vector<schema::StoredRun> runs = schema::stored_runs(store);
  const schema::StoredRun& run = find_run(runs, o);
  const std::vector<schema::Frame> frames = schema::list_frames(store, run.run);
  if (o.list) {
    std::cout << "step\ttime\tstrain\tlees_edwards_offset\tfinal\n";
    for (const auto& f : frames)
      std::cout << f.step << "\t" << f.time << "\t" << f.strain << "\t" << f.offset << "\t"
                << (f.final ? 1 : 0) << "\n";
    return;
  }
  const std::vector<schema::Frame> chosen = select_frames(frames, o.frames, run.run_id);
  if (o.format == "lammps-data" && chosen.size() != 1)
    throw UsageError("--format lammps-data holds one frame, --frames chose " +
                     std::to_string(chosen.size()) + ": choose one, or use lammps-dump");
  double gamma_dot = 0;
  {
    schema::Statement s = store.prepare("SELECT gamma_dot FROM runs WHERE run = ?");
    s.bind(1, run.run);
    if (s.step()) gamma_dot = s.column_double(0);
  }
  schema::write_output_file(
      o.out, "--out",
      [&](std::ostream& out) {
        for (const auto& listed : chosen) {
          const schema::Frame frame = schema::read_frame(store, run.run, listed.step);
          if (o.format == "lammps-data") {
            schema::write_lammps_data(
                out, frame,
                "spinshear run " + run.run_id + " step " + std::to_string(frame.step) + " strain " +
                    std::to_string(frame.strain) +
                    (frame.particles.monodisperse() ? ": disks of radius 1 and mass 1 (atom_style "
                                                      "sphere), "
                                                    : ": disks of their radius r and mass r^2 "
                                                      "(atom_style sphere), ") +
                    "Lees-Edwards offset as the xy tilt");
          } else if (o.format == "lammps-dump") {
            schema::write_lammps_dump(out, frame, gamma_dot > 0 || frame.offset != 0.0);
          } else {
            schema::write_extxyz(out, frame);
          }
        }
      },
      {o.store});
  std::cerr << "spinshear: wrote " << chosen.size() << " frame" << (chosen.size() == 1 ? "" : "s")
            << " of run " << run.run_id << " to " << o.out << " (" << o.format << ")\n";
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Write frames of a stored run as a LAMMPS data or dump file or extended XYZ "
      "(OVITO, ASE)");
  cmd->add_option("store", options->store,
                  "run store or campaign database (SQLite), or a campaign folder (the store of "
                  "its run --run)")
      ->required()
      ->check(store_or_folder);
  cmd->add_option("--run", options->run,
                  "run_id (or a unique prefix); needed when the store "
                  "holds more than one run")
      ->check(non_empty);
  cmd->add_option("--frames", options->frames,
                  "last, all, or steps and ranges such as 1000,2000-5000")
      ->capture_default_str()
      ->check(non_empty);
  cmd->add_option("--format", options->format, "lammps-data (one frame), lammps-dump or extxyz")
      ->check(CLI::IsMember({"lammps-data", "lammps-dump", "extxyz"}));
  cmd->add_option("--out", options->out, "the file to write")->check(non_empty);
  cmd->add_flag("--list", options->list, "list the run's frames (step, time, strain, offset)");
  cmd->callback([options]() { run_export(*options); });
}

}  // namespace spinshear::apps
