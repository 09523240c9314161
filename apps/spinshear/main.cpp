// spinshear: thin command line over the engine, store, runner and analysis libraries.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "help.hpp"
#include "spinshear/engine/scene.hpp"
#include "spinshear/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "spinshear: sheared, torqued 2D frictional disks and their micropolar constitutive laws",
      "spinshear"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("spinshear ") + spinshear::code_version());
  spinshear::apps::add_simulate_command(app);
  spinshear::apps::add_plan_command(app);
  spinshear::apps::add_run_command(app);
  spinshear::apps::add_run_one_command(app);
  spinshear::apps::add_status_command(app);
  spinshear::apps::add_merge_command(app);
  spinshear::apps::add_tables_command(app);
  spinshear::apps::add_fit_command(app);
  spinshear::apps::add_report_command(app);
  spinshear::apps::add_export_command(app);
  spinshear::apps::add_help_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    // A subcommand's own exit code (run-one's 75 for a locked run, run's 1 for a failed run).
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" of CLI11 with code 0; every other one is a usage error,
    // and a usage error exits 2 (docs/slurm.md), not CLI11's own codes.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const spinshear::engine::SceneError& e) {
    std::cerr << "spinshear: invalid " << e.key() << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "spinshear: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
