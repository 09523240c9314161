// Runs that start from a LAMMPS data file: the simulation gets the file's disks, the file's
// hash (not its name) is part of the identity.
#include <gtest/gtest.h>

#include <fstream>

#include "../schema/test_support.hpp"
#include "spinshear/schema/initial_state.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/snapshot_store.hpp"

namespace spinshear::schema {
namespace {

using testing::TempDir;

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
  engine::Simulation sim(spec.scene);
  place_initial_state(spec, sim);
  EXPECT_EQ(sim.particles().x, packing.x);
  EXPECT_EQ(sim.particles().y, packing.y);
  EXPECT_EQ(sim.particles().vx, packing.vx);
  EXPECT_EQ(sim.particles().omega, packing.omega);

  // Through a store: it completes, and its final frame has the file's N.
  const RunResult result = execute_run(spec, dir / "run.sqlite");
  EXPECT_EQ(result.outcome, RunOutcome::completed);
  EXPECT_EQ(result.particles, packing.size());
}

TEST(Import, WithoutVelocitiesTheSceneAssignsThem) {
  TempDir dir;
  write_packing(dir / "p.data");
  std::string text = testing::read_text(dir / "p.data");
  text.erase(text.find("\nVelocities"));
  testing::write_text(dir / "positions.data", text + "\n");
  RunSpec spec = sheared_spec();
  start_from(spec, load_initial_state(dir / "positions.data", 0.25));
  EXPECT_FALSE(spec.initial->has_velocities);
  engine::Simulation sim(spec.scene);
  place_initial_state(spec, sim);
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

}  // namespace
}  // namespace spinshear::schema
