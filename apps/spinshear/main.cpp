// spinshear: thin command line over the engine, store, runner and analysis libraries.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "help.hpp"
#include "option_checks.hpp"
#include "spinshear/analysis/campaign.hpp"
#include "spinshear/engine/scene.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/schema/output_file.hpp"
#include "spinshear/schema/store.hpp"
#include "spinshear/version.hpp"
#include "usage_error.hpp"

namespace {

// The mistakes of what the user typed (exit 2), as the libraries name them; anything else is a
// failure of the work itself (exit 1).
bool usage_error(const std::exception& e) {
  return dynamic_cast<const spinshear::apps::UsageError*>(&e) != nullptr ||
         // a file given as a store that is none (a folder, a device, another program's database)
         dynamic_cast<const spinshear::schema::NotAStoreError*>(&e) != nullptr ||
         // an output that would overwrite a store or an input
         dynamic_cast<const spinshear::schema::OutputRefused*>(&e) != nullptr ||
         // a campaign file or folder that is none
         dynamic_cast<const spinshear::runner::TargetError*>(&e) != nullptr ||
         // a --runs condition that is not one expression, or that does not end
         dynamic_cast<const spinshear::analysis::RunsConditionError*>(&e) != nullptr;
}

}  // namespace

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
    spinshear::apps::refuse_escapes(argc, argv);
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
  } catch (const std::bad_alloc&) {
    // Every input that sizes an allocation is checked against the memory budget before it is
    // made; one that still fails is the machine's limit, said as such and not as a crash.
    std::cerr << "spinshear: out of memory: the machine (or ulimit -v) cannot give what this "
                 "command needs; give a smaller --max-memory or smaller inputs\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "spinshear: " << e.what() << "\n";
    return usage_error(e) ? 2 : 1;
  }
  return 0;
}
