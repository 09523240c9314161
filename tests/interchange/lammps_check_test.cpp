// Checked against the real LAMMPS (SPINSHEAR_LMP, Debian's `lmp`): it reads and runs an
// exported sheared state, its pair gran/hooke (normal spring only, μ = 0) gives spinshear's
// forces to rounding, and a file written by its write_data imports exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/snapshot_store.hpp"
#include "support/lammps.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::read_text;
using test_support::TempDir;
using test_support::write_text;

using test_support::run_lammps;
const char* const kSetup = test_support::kLammpsSetup;

// gran/hooke's kn is a force per unit overlap (F = kn (r_i + r_j − r) n, pair_gran_hooke.cpp):
// kn = 1 is κ = 1; gamma_n = 0 (no normal damping, as physics.md §2); xmu = 0: no tangential
// force at all.
const char* const kNormalSpringOnly =
    "pair_style gran/hooke 1.0 NULL 0.0 NULL 0.0 0\npair_coeff * *\n";

TEST(LammpsCheck, AnExportedShearedStateRunsInLammps) {
  TempDir dir;
  RunSpec spec = test_support::small_spec(0.6);
  spec.record = {false, false, false};
  execute_run(spec, dir / "run.sqlite");
  const auto exported =
      test_support::run_spinshear({"export", (dir / "run.sqlite").string(), "--format",
                                   "lammps-data", "--out", (dir / "state.data").string()},
                                  dir.path());
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  Store store(dir / "run.sqlite", {.read_only = true});
  const Frame frame = read_frame(store, 1, spec.protocol.total_steps());
  ASSERT_NE(lammps_tilt(frame.offset, frame.box), 0.0);

  std::ostringstream script;
  script.precision(17);
  script << kSetup << "read_data state.data\n"
         << "pair_style gran/hooke 1.0 NULL 0.0 1.0 " << spec.scene.mu << " 1\npair_coeff * *\n"
         << "timestep " << spec.scene.dt << "\n"
         << "compute mass all property/atom mass\n"
         << "dump start all custom 1 start.dump id c_mass x y vx vy omegaz\n"
         << "dump_modify start format float %.17g\nrun 0\nundump start\n"
         << "fix integrate all nve/sphere disc\n"
         << "fix shear all deform 1 xy erate " << spec.scene.gamma_dot << " remap v flip yes\n"
         << "fix plane all enforce2d\nthermo 100\nrun 300\n";
  const std::string out = run_lammps(dir, script.str());
  std::smatch loop;
  ASSERT_TRUE(std::regex_search(
      out, loop, std::regex(R"(Loop time of \S+ on 1 procs for 300 steps with (\d+) atoms)")))
      << out;
  EXPECT_EQ(std::stoul(loop[1]), frame.particles.size());

  // What LAMMPS read: mass 1, and our positions and velocities (its triclinic box converts
  // positions to fractions and back, which may change the last bit).
  std::istringstream dump(read_text(dir / "start.dump"));
  std::string line;
  for (int k = 0; k < 9; ++k) std::getline(dump, line);
  std::size_t atoms = 0;
  const double tilt = lammps_tilt(frame.offset, frame.box);
  while (std::getline(dump, line)) {
    std::istringstream row(line);
    std::size_t id;
    double mass, x, y, vx, vy, omegaz;
    row >> id >> mass >> x >> y >> vx >> vy >> omegaz;
    const std::size_t i = id - 1;
    EXPECT_EQ(mass, 1.0);
    EXPECT_NEAR(
        x, position_in_tilted_cell(frame.particles.x[i], frame.particles.y[i], tilt, frame.box),
        1e-12);
    EXPECT_NEAR(y, frame.particles.y[i], 1e-12);
    EXPECT_EQ(vx, frame.particles.vx[i]);
    EXPECT_EQ(vy, frame.particles.vy[i]);
    EXPECT_EQ(omegaz, frame.particles.omega[i]);
    ++atoms;
  }
  EXPECT_EQ(atoms, frame.particles.size());
}

// LAMMPS's read_dump takes the box (with its tilt) and the per-atom columns of our dump.
TEST(LammpsCheck, LammpsReadsTheExportedDump) {
  TempDir dir;
  RunSpec spec = test_support::small_spec(0.6);
  spec.record = {false, false, false};
  spec.snapshot_every = 3000;
  execute_run(spec, dir / "run.sqlite");
  // The data file sets up the atoms (at the last frame's tilt), the dump replaces the box and
  // the state by frame 6000's.
  for (const char* format : {"lammps-data", "lammps-dump"}) {
    const auto exported = test_support::run_spinshear(
        {"export", (dir / "run.sqlite").string(), "--frames",
         std::string(format) == "lammps-data" ? "last" : "6000", "--format", format, "--out",
         (dir / (std::string("state.") + format)).string()},
        dir.path());
    ASSERT_EQ(exported.exit_code, 0) << exported.err;
  }
  Store store(dir / "run.sqlite", {.read_only = true});
  const Frame frame = read_frame(store, 1, 6000);
  const double tilt = lammps_tilt(frame.offset, frame.box);
  ASSERT_NE(tilt, 0.0);
  std::ostringstream script;
  script << kSetup << "read_data state.lammps-data\n"
         << kNormalSpringOnly << "read_dump state.lammps-dump 6000 x y vx vy box yes\n"
         << "variable tilt equal xy\nprint \"tilt $(v_tilt:%.17g)\"\n"
         << "write_dump all custom read.dump id x y vx vy modify format float %.17g sort id\n";
  const std::string out = run_lammps(dir, script.str());
  std::smatch printed;
  ASSERT_TRUE(std::regex_search(out, printed, std::regex(R"(\ntilt (\S+))"))) << out;
  EXPECT_EQ(std::stod(printed[1]), tilt);
  std::istringstream dump(read_text(dir / "read.dump"));
  std::string line;
  for (int k = 0; k < 9; ++k) std::getline(dump, line);
  std::size_t atoms = 0;
  const engine::Particles& p = frame.particles;
  while (std::getline(dump, line)) {
    std::istringstream row(line);
    std::size_t id;
    double x, y, vx, vy;
    row >> id >> x >> y >> vx >> vy;
    const std::size_t i = id - 1;
    EXPECT_NEAR(x, position_in_tilted_cell(p.x[i], p.y[i], tilt, frame.box), 1e-12);
    EXPECT_NEAR(y, p.y[i], 1e-12);
    EXPECT_EQ(vx, p.vx[i]);
    EXPECT_EQ(vy, p.vy[i]);
    ++atoms;
  }
  EXPECT_EQ(atoms, p.size());
}

// A dense frictionless state with sizeable overlaps, in a periodic unsheared box.
engine::Simulation dense_frictionless_state() {
  engine::Scene s;
  s.nu = 0.82;
  s.mu = 0.0;
  s.gamma_dot = 0.0;
  s.box = 20.0;
  s.seed = 3;
  s.velocity_noise = 0.3;
  engine::Simulation sim(s);
  sim.advance(2000);
  return sim;
}

TEST(LammpsCheck, ForcesAgreeWithGranHookeToRounding) {
  TempDir dir;
  engine::Simulation sim = dense_frictionless_state();
  const engine::ContactSums sums = sim.evaluate_forces_now();
  ASSERT_GT(sums.contacts, sim.size());
  ASSERT_GT(sums.max_overlap, 0.01);
  {
    std::ofstream out(dir / "state.data");
    write_lammps_data(out, frame_of(sim), "forces check");
  }
  std::ostringstream script;
  script << kSetup << "read_data state.data\n"
         << kNormalSpringOnly << "dump forces all custom 1 forces.dump id fx fy\n"
         << "dump_modify forces format float %.17g sort id\nrun 0\n";
  run_lammps(dir, script.str());

  std::istringstream dump(read_text(dir / "forces.dump"));
  std::string line;
  for (int k = 0; k < 9; ++k) std::getline(dump, line);
  const engine::Particles& p = sim.particles();
  double largest_force = 0, worst_relative = 0, worst_absolute = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    largest_force = std::max(largest_force, std::hypot(p.fx[i], p.fy[i]));
  std::size_t atoms = 0, loaded = 0;
  while (std::getline(dump, line)) {
    std::istringstream row(line);
    std::size_t id;
    double fx, fy;
    row >> id >> fx >> fy;
    const std::size_t i = id - 1;
    const double difference = std::hypot(fx - p.fx[i], fy - p.fy[i]);
    const double force = std::hypot(p.fx[i], p.fy[i]);
    worst_absolute = std::max(worst_absolute, difference);
    if (force > 1e-3 * largest_force) {
      worst_relative = std::max(worst_relative, difference / force);
      ++loaded;
    } else {
      EXPECT_LT(difference, 1e-12) << "atom " << id;
    }
    ++atoms;
  }
  ASSERT_EQ(atoms, p.size());
  EXPECT_GT(loaded, p.size() / 2);
  std::cout << "forces of " << atoms << " disks (" << sums.contacts << " contacts, largest overlap "
            << sums.max_overlap << " a): max |F_spinshear - F_lammps| / |F| = " << worst_relative
            << ", max |dF| = " << worst_absolute << " (largest |F| " << largest_force << ")\n";
  ::testing::Test::RecordProperty("max_relative_force_difference", std::to_string(worst_relative));
  EXPECT_LT(worst_relative, 1e-12);
}

TEST(LammpsCheck, AWriteDataFileImportsExactly) {
  TempDir dir;
  engine::Scene s;
  s.nu = 0.75;
  s.gamma_dot = 0.0;
  s.box = 20.0;
  s.seed = 4;
  s.velocity_noise = 0.02;
  engine::Simulation sim(s);
  sim.advance(1000);
  {
    std::ofstream out(dir / "state.data");
    write_lammps_data(out, frame_of(sim), "write_data check");
  }
  std::ostringstream script;
  script << kSetup << "read_data state.data\n" << kNormalSpringOnly << "write_data written.data\n";
  run_lammps(dir, script.str());
  const std::string written = read_text(dir / "written.data");
  ASSERT_NE(written.find("write_data"), std::string::npos) << written.substr(0, 200);
  const ImportedPacking packing = read_lammps_data(dir / "written.data");
  const engine::Particles& p = sim.particles();
  EXPECT_EQ(packing.box, sim.box().length());
  EXPECT_TRUE(packing.has_velocities);
  ASSERT_EQ(packing.particles.size(), p.size());
  EXPECT_EQ(packing.particles.x, p.x);
  EXPECT_EQ(packing.particles.y, p.y);
  EXPECT_EQ(packing.particles.vx, p.vx);
  EXPECT_EQ(packing.particles.vy, p.vy);
  EXPECT_EQ(packing.particles.omega, p.omega);
}

// A packing made by LAMMPS itself (random disks pushed apart by a soft potential; its file has
// the atoms out of id order, image flags and a Pair Coeffs section) is read in id order and
// sheared here.
TEST(LammpsCheck, APackingMadeByLammpsIsShearedHere) {
  TempDir dir;
  run_lammps(dir, std::string(kSetup) +
                      "region box block 0 20 0 20 -0.5 0.5\ncreate_box 1 box\n"
                      "create_atoms 1 random 90 12345 NULL\nset type 1 diameter 2.0\n"
                      "set type 1 density 0.238732414637843\npair_style soft 2.0\n"
                      "pair_coeff * * 10.0\nfix plane all enforce2d\n"
                      "minimize 0 1e-12 10000 100000\n"
                      "velocity all create 0.001 4 dist gaussian\nwrite_data packing.data\n");
  const ImportedPacking packing = read_lammps_data(dir / "packing.data");
  ASSERT_EQ(packing.particles.size(), 90u);
  EXPECT_EQ(packing.box, 20.0);
  // Atom ids are out of order in the file; the particles are in id order.
  std::istringstream text(read_text(dir / "packing.data"));
  std::string line;
  while (std::getline(text, line) && line.rfind("Atoms", 0) != 0) {
  }
  std::getline(text, line);
  std::size_t checked = 0;
  while (std::getline(text, line) && !line.empty()) {
    std::istringstream row(line);
    std::size_t id, type;
    double diameter, density, x, y;
    row >> id >> type >> diameter >> density >> x >> y;
    EXPECT_EQ(packing.particles.x[id - 1], x);
    EXPECT_EQ(packing.particles.y[id - 1], y);
    ++checked;
  }
  EXPECT_EQ(checked, 90u);

  const auto db = dir / "sheared.sqlite";
  const auto sheared = test_support::run_spinshear(
      {"simulate", "--quiet", "--initial", (dir / "packing.data").string(), "--mu", "0.3",
       "--gamma-dot", "1e-2", "--warmup-strain", "0.1", "--measure-strain", "0.2", "--db",
       db.string()},
      dir.path());
  ASSERT_EQ(sheared.exit_code, 0) << sheared.err;
  EXPECT_EQ(test_support::scalar(db, "SELECT N, status FROM runs"), "90|complete");
  EXPECT_NE(test_support::scalar(db, "SELECT canonical FROM runs").find("initial=" + packing.hash),
            std::string::npos);
}

}  // namespace
}  // namespace spinshear::schema
