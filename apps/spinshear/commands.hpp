#pragma once
// The spinshear subcommands: each registers its options and a callback on the CLI11 app.
#include <CLI/CLI.hpp>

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

}  // namespace spinshear::apps
