// Runs that start from a LAMMPS data file: the simulation gets the file's disks, the file's
// hash (not its name) is part of the identity, and simulate and campaigns take it.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/start_simulation.hpp"
#include "spinshear/schema/initial_state.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/snapshot_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using runner::initial_particles;
using runner::start_simulation;
using test_support::run_spinshear;
using test_support::TempDir;

// A packing made "elsewhere": an unsheared state of N = 49 disks in a 16 × 16 box.
engine::Particles write_packing(const std::filesystem::path& file, std::uint64_t seed = 8) {
  engine::Scene s;
  s.nu = 0.6;
  s.mu = 0.0;
  s.gamma_dot = 0.0;
  s.box = 16;
  s.seed = seed;
  engine::Simulation sim(s);
  sim.advance(300);
  std::ofstream out(file);
  write_lammps_data(out, frame_of(sim), "a packing");
  return sim.particles();
}

RunSpec sheared_spec() {
  RunSpec spec;
  spec.scene.mu = 0.3;
  spec.scene.gamma_dot = 1e-2;
  spec.scene.seed = 3;
  spec.protocol.warmup_steps = 1000;
  spec.protocol.measure_steps = 2000;
  spec.protocol.sample_interval = 20;
  return spec;
}

TEST(Import, TheRunStartsFromTheFilesDisks) {
  TempDir dir;
  const engine::Particles packing = write_packing(dir / "p.data");
  RunSpec spec = sheared_spec();
  start_from(spec, load_initial_state(dir / "p.data", 0.25));
  EXPECT_EQ(spec.scene.box, 16.0);
  EXPECT_EQ(spec.scene.particle_count(), packing.size());
  const engine::Simulation sim = start_simulation(spec);
  EXPECT_EQ(sim.particles().x, packing.x);
  EXPECT_EQ(sim.particles().y, packing.y);
  EXPECT_EQ(sim.particles().vx, packing.vx);
  EXPECT_EQ(sim.particles().omega, packing.omega);

  // Through a store: it completes, and its final frame has the file's N.
  const RunResult result = execute_run(spec, dir / "run.sqlite");
  EXPECT_EQ(result.outcome, RunOutcome::completed);
  EXPECT_EQ(result.particles, packing.size());
}

// A packing of two sizes keeps each disk's radius: the file gives the sizes (and ν = Σ π r²/L²),
// the run starts from the same disks, and the store holds their radii.
TEST(Import, APackingOfTwoSizesKeepsItsRadii) {
  TempDir dir;
  engine::Scene s;
  s.nu = 0.6;
  s.mu = 0.0;
  s.gamma_dot = 0.0;
  s.box = 20;
  s.sizes = engine::size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  engine::Simulation placed(s);
  placed.advance(300);
  {
    std::ofstream out(dir / "two.data");
    write_lammps_data(out, frame_of(placed), "two sizes");
  }
  const ImportedPacking packing = read_lammps_data(dir / "two.data");
  EXPECT_EQ(packing.particles.radius, placed.particles().radius);
  RunSpec spec = sheared_spec();
  start_from(spec, load_initial_state(dir / "two.data", 0.25));
  EXPECT_EQ(spec.scene.sizes.kind, engine::SizeKind::given);
  EXPECT_EQ(spec.scene.particle_count(), placed.size());
  EXPECT_NEAR(spec.scene.realised_nu(), s.realised_nu(), 1e-12);
  const engine::Simulation sim = start_simulation(spec);
  EXPECT_EQ(sim.particles().x, placed.particles().x);
  EXPECT_EQ(sim.particles().radius, placed.particles().radius);
  execute_run(spec, dir / "run.sqlite");
  EXPECT_EQ(
      test_support::scalar(dir / "run.sqlite", "SELECT count(*), sum(radius = 1.4) FROM particles"),
      std::to_string(placed.size()) + "|" +
          std::to_string(
              std::count(placed.particles().radius.begin(), placed.particles().radius.end(), 1.4)));
  EXPECT_EQ(test_support::scalar(dir / "run.sqlite", "SELECT size_distribution FROM runs"),
            "given,disks=" + std::to_string(placed.size()));
}

// Starting from the file's disks without placing any first continues exactly as placing a random
// packing and then replacing it by the file's disks (the way import worked before) did.
TEST(Import, StartingFromTheDisksIsBitIdenticalToReplacingAPlacedPacking) {
  TempDir dir;
  write_packing(dir / "p.data");
  RunSpec spec = sheared_spec();
  start_from(spec, load_initial_state(dir / "p.data", 0.25));
  engine::Simulation replaced(spec.scene);
  replaced.set_particles(initial_particles(spec));
  engine::Simulation started = start_simulation(spec);
  EXPECT_EQ(started.placement().monte_carlo_sweeps, 0u);  // nothing placed
  EXPECT_EQ(started.neighbour_list().builds(), 1u);       // the placed packing's build is saved
  for (auto* sim : {&replaced, &started}) sim->advance(1500);
  const engine::Particles& a = replaced.particles();
  const engine::Particles& b = started.particles();
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.vy, b.vy);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.torque, b.torque);
  EXPECT_EQ(replaced.neighbour_list().builds(), started.neighbour_list().builds() + 1);
}

// A crystal at ν = 0.896 is sheared as it is: only the file's disks, nothing placed. Random
// placement of these 224 disks in this box fails (after some 3 s of CPU: "this box holds up to
// nu = 0.8318"), so an import that placed first could not start from this file at all.
TEST(Import, ADensePackingStartsWithoutRandomPlacement) {
  TempDir dir;
  constexpr std::size_t columns = 14, rows = 16;  // rows/columns near 2/sqrt(3): nearly regular
  const double spacing = 2.0 * 1.001;             // [a]: no two disks touch
  const double length = columns * spacing;
  Frame frame;
  frame.box = length;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < columns; ++c) {
      frame.particles.x.push_back((static_cast<double>(c) + 0.5 * static_cast<double>(r % 2)) *
                                  spacing);
      frame.particles.y.push_back((static_cast<double>(r) + 0.5) * length / rows);
    }
  const std::size_t n = frame.particles.x.size();
  for (auto* field : {&frame.particles.vx, &frame.particles.vy, &frame.particles.omega,
                      &frame.particles.fx, &frame.particles.fy, &frame.particles.torque})
    field->assign(n, 0.0);
  {
    std::ofstream out(dir / "crystal.data");
    write_lammps_data(out, frame, "a hexagonal crystal");
  }
  RunSpec spec = sheared_spec();
  spec.scene.mu = 0.0;
  start_from(spec, load_initial_state(dir / "crystal.data", 0.0));
  EXPECT_GT(spec.scene.nu, 0.895);
  EXPECT_EQ(spec.scene.particle_count(), n);
  engine::Simulation sim = start_simulation(spec);
  EXPECT_EQ(sim.particles().x, frame.particles.x);
  EXPECT_EQ(sim.particles().y, frame.particles.y);
  EXPECT_EQ(sim.placement().monte_carlo_sweeps, 0u);
  sim.advance(500);
  EXPECT_EQ(sim.step_count(), 500u);
  EXPECT_LT(sim.evaluate_forces_now().max_overlap, 0.05);  // [a]

  // The same through a store.
  spec.protocol.warmup_steps = 200;
  spec.protocol.measure_steps = 400;
  const RunResult result = execute_run(spec, dir / "crystal.sqlite");
  EXPECT_EQ(result.outcome, RunOutcome::completed);
  EXPECT_EQ(result.particles, n);
}

TEST(Import, ABoxOutsideTheRegistrysRangeIsRefusedInItsWords) {
  TempDir dir;
  Frame frame;
  frame.box = 6.0;  // below the smallest box, 8a
  frame.particles.x = {1.5};
  frame.particles.y = {3.0};
  for (auto* field : {&frame.particles.vx, &frame.particles.vy, &frame.particles.omega,
                      &frame.particles.fx, &frame.particles.fy, &frame.particles.torque})
    field->assign(1, 0.0);
  {
    std::ofstream out(dir / "small.data");
    write_lammps_data(out, frame, "one disk in a small box");
  }
  RunSpec spec = sheared_spec();
  try {
    start_from(spec, load_initial_state(dir / "small.data", 0.25));
    ADD_FAILURE() << "a box of 6a was accepted";
  } catch (const engine::SceneError& e) {
    EXPECT_EQ(e.key(), "initial");
    const std::string message = e.what();
    EXPECT_NE(message.find("small.data: it gives box = 6, but box must be " +
                           find_parameter("box")->allowed()),
              std::string::npos)
        << message;
  }
}

TEST(Import, WithoutVelocitiesTheSceneAssignsThem) {
  TempDir dir;
  write_packing(dir / "p.data");
  std::string text = test_support::read_text(dir / "p.data");
  text.erase(text.find("\nVelocities"));
  test_support::write_text(dir / "positions.data", text + "\n");
  RunSpec spec = sheared_spec();
  start_from(spec, load_initial_state(dir / "positions.data", 0.25));
  EXPECT_FALSE(spec.initial->has_velocities);
  const engine::Simulation sim = start_simulation(spec);
  for (std::size_t i = 0; i < sim.size(); ++i)
    EXPECT_EQ(sim.particles().omega[i], -0.5 * spec.scene.gamma_dot);  // physics.md §3
}

TEST(Import, TheFilesHashIsPartOfTheIdentityAndItsNameIsNot) {
  TempDir dir;
  write_packing(dir / "a.data");
  std::filesystem::copy_file(dir / "a.data", dir / "b.data");
  write_packing(dir / "c.data", 9);
  auto spec_of = [&](const char* name) {
    RunSpec spec = sheared_spec();
    start_from(spec, load_initial_state(dir / name, 0.25));
    return spec;
  };
  const RunSpec a = spec_of("a.data");
  EXPECT_NE(a.canonical().find("initial=" + a.initial->hash + "\n"), std::string::npos);
  EXPECT_EQ(a.id(), spec_of("b.data").id());
  EXPECT_NE(a.id(), spec_of("c.data").id());
  RunSpec placed = sheared_spec();
  placed.scene.box = a.scene.box;
  placed.scene.nu = a.scene.nu;
  EXPECT_EQ(placed.canonical().find("initial"), std::string::npos);
  EXPECT_NE(placed.id(), a.id());
}

TEST(Import, SimulateTakesAFileAndNamesWhatDoesNotFit) {
  TempDir dir;
  write_packing(dir / "p.data");
  const std::vector<std::string> base = {"simulate",        "--quiet", "--gamma-dot",      "1e-2",
                                         "--warmup-strain", "0.1",     "--measure-strain", "0.2"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> arguments = base;
    arguments.insert(arguments.end(), extra.begin(), extra.end());
    return run_spinshear(arguments, dir.path());
  };
  const auto db = (dir / "run.sqlite").string();
  const auto ok = with({"--initial", (dir / "p.data").string(), "--db", db, "--json"});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(test_support::scalar(dir / "run.sqlite", "SELECT canonical FROM runs").find("initial="),
            std::string::npos);
  EXPECT_EQ(test_support::scalar(dir / "run.sqlite", "SELECT N, box FROM runs"), "49|0x1p+4");

  const auto both = with({"--initial", (dir / "p.data").string(), "--nu", "0.5"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("nu, box and size_distribution come from the initial file"),
            std::string::npos)
      << both.err;

  // A sheared export has the offset as its tilt: not a state a run can start from.
  const auto exported = (dir / "sheared.data").string();
  ASSERT_EQ(run_spinshear({"export", db, "--format", "lammps-data", "--out", exported}, dir.path())
                .exit_code,
            0);
  const auto tilted = with({"--initial", exported});
  EXPECT_EQ(tilted.exit_code, 2);  // a file that does not fit is invalid input
  EXPECT_NE(tilted.err.find(exported + ":"), std::string::npos) << tilted.err;
  EXPECT_NE(tilted.err.find("the box is tilted"), std::string::npos) << tilted.err;
}

TEST(Import, ACampaignTakesAFileRelativeToItself) {
  TempDir dir;
  const engine::Particles packing = write_packing(dir / "packing.data");
  const std::string campaign = R"([campaign]
seed = 1

[scene]
initial = "packing.data"
gamma_dot = 1e-2

[grid]
mu = [0.1, 0.3]
)";
  test_support::write_text(dir / "c.toml", campaign);
  const runner::Campaign c = runner::load_campaign(dir / "c.toml");
  ASSERT_EQ(c.runs.size(), 2u);
  for (const auto& run : c.runs) {
    EXPECT_EQ(run.spec.scene.box, 16.0);
    EXPECT_EQ(run.spec.scene.particle_count(), packing.size());
    ASSERT_TRUE(run.spec.initial);
    EXPECT_EQ(run.spec.initial->particles.x, packing.x);
  }

  std::string with_nu = campaign;
  with_nu.replace(with_nu.find("mu = [0.1, 0.3]"), 15, "mu = [0.1]\nnu = [0.5]");
  test_support::write_text(dir / "nu.toml", with_nu);
  try {
    runner::load_campaign(dir / "nu.toml");
    FAIL() << "nu and initial together were accepted";
  } catch (const runner::CampaignError& e) {
    ASSERT_FALSE(e.diagnostics().empty());
    EXPECT_EQ(e.diagnostics()[0].key, "scene.initial");
    EXPECT_EQ(e.diagnostics()[0].line, 5u);
    EXPECT_NE(
        e.diagnostics()[0].message.find("nu, box and size_distribution come from the initial file"),
        std::string::npos);
  }
  std::string missing = campaign;
  missing.replace(missing.find("packing.data"), 12, "nothing.data");
  test_support::write_text(dir / "missing.toml", missing);
  try {
    runner::load_campaign(dir / "missing.toml");
    FAIL() << "a missing initial file was accepted";
  } catch (const runner::CampaignError& e) {
    ASSERT_FALSE(e.diagnostics().empty());
    EXPECT_EQ(e.diagnostics()[0].key, "scene.initial");
    EXPECT_NE(e.diagnostics()[0].message.find("nothing.data: cannot open the file"),
              std::string::npos)
        << e.diagnostics()[0].message;
  }
}

}  // namespace
}  // namespace spinshear::schema
