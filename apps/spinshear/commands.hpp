#pragma once
// The spinshear subcommands: each registers its options and a callback on the CLI11 app.
#include <CLI/CLI.hpp>
#include <string>

#include "option_checks.hpp"

namespace spinshear::apps {

void add_simulate_command(CLI::App& app);
void add_plan_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_run_one_command(CLI::App& app);
void add_status_command(CLI::App& app);
void add_merge_command(CLI::App& app);
void add_tables_command(CLI::App& app);
void add_fit_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_export_command(CLI::App& app);

/// The campaign a command reads (merge, status): TARGET, a folder or a campaign file, and --dir,
/// the folder beside a campaign file given as target (runner::resolve_target).
inline void add_campaign_target(CLI::App& cmd, std::string& target, std::string& dir) {
  cmd.add_option("target", target,
                 "the campaign's folder, or its campaign file (then the folder is --dir or the "
                 "default beside it)")
      ->required()
      ->check(file_or_folder);
  cmd.add_option("--dir", dir, "the campaign's folder, with a campaign file as target")
      ->check(non_empty);
}

}  // namespace spinshear::apps
