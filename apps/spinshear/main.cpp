// spinshear: thin command line over the engine, store, runner and analysis libraries.
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "commands.hpp"
#include "spinshear/engine/scene.hpp"

int main(int argc, char** argv) {
  CLI::App app{"spinshear: sheared, torqued 2D frictional disks and their micropolar constitutive laws"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "spinshear 0.1.0");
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const spinshear::engine::SceneError& e) {
    std::cerr << "spinshear: invalid " << e.key() << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "spinshear: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
