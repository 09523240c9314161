// spinshear merge: one campaign database with every complete run of a campaign folder, in the
// schema of a run store; idempotent (a run already merged is not copied again).
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/merge_runs.hpp"
#include "spinshear/schema/parameters.hpp"

namespace spinshear::apps {

namespace {

struct MergeOptions {
  std::string target;
  std::string dir;
  std::string out;
  bool prune = false;
};

void run_merge(const MergeOptions& o) {
  const runner::Target target = runner::resolve_target(o.target, o.dir);
  const std::filesystem::path out =
      o.out.empty() ? target.dir.campaign_db() : std::filesystem::path(o.out);
  const runner::FolderMergeReport r = runner::merge_runs(
      target.dir, out,
      {.prune = o.prune, .on_progress = runner::merge_progress_on_stderr("spinshear merge")});
  std::cout << "merged " << r.merged << (r.merged == 1 ? " run" : " runs") << " into "
            << out.string() << " (" << r.already_present << " there already";
  if (r.not_complete) std::cout << "; " << r.not_complete << " not complete, left out";
  if (r.running) std::cout << "; " << r.running << " running, left out";
  if (r.without_store) std::cout << "; " << r.without_store << " never started";
  if (r.replaced) std::cout << "; " << r.replaced << " grown since, replaced";
  if (r.superseded)
    std::cout << "; " << r.superseded << " made by an older spinshear and redone, replaced";
  std::cout << "): it holds " << r.runs_in_database << " complete "
            << (r.runs_in_database == 1 ? "run" : "runs") << "\n";
  if (o.prune)
    std::cout << "pruned " << r.pruned << (r.pruned == 1 ? " run store" : " run stores") << " ("
              << schema::memory_text(r.pruned_bytes)
              << "): their runs are complete in the database and can no longer grow\n";
  for (const auto& [id, message] : r.errors)
    std::cerr << "spinshear merge: run " << id << " not merged: " << message << "\n";
  if (!r.errors.empty()) throw CLI::RuntimeError(1);
}

}  // namespace

void add_merge_command(CLI::App& app) {
  auto options = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Merge every complete run of a campaign folder into one database (default "
      "DIR/campaign.sqlite, same schema as a run store); running it again adds only new runs");
  add_campaign_target(*cmd, options->target, options->dir);
  cmd->add_option("--out", options->out, "the database to write (default: DIR/campaign.sqlite)")
      ->check(non_empty);
  cmd->add_flag("--prune", options->prune,
                "then remove the store of every complete run the database holds up to date "
                "(never one that is running or not complete); its folder keeps pruned.txt, so "
                "run and status still know it is complete, but it can no longer grow");
  cmd->callback([options]() { run_merge(*options); });
}

}  // namespace spinshear::apps
