// The LAMMPS data and dump writers, extended XYZ and the data-file reader: exact round trips,
// the sheared image of the tilted cell, and an error naming what does not fit.
#include "spinshear/schema/lammps_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/snapshot_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"
#include "support/test_names.hpp"

namespace spinshear::schema {
namespace {

using test_support::TempDir;

engine::Scene sheared_scene() {
  engine::Scene s;
  s.nu = 0.6;
  s.mu = 0.3;
  s.gamma_dot = 0.05;
  s.box = 16;
  s.seed = 5;
  return s;
}

TEST(LammpsFiles, TheDensityGivesAMassOfExactlyOneAsLammpsComputesIt) {
  const double density = lammps_unit_mass_density();
  EXPECT_EQ(density * (4.0 * 3.14159265358979323846 / 3.0 * 1.0 * 1.0 * 1.0), 1.0);
  EXPECT_NEAR(density, 3.0 / (4.0 * M_PI), 1e-16);
}

TEST(LammpsFiles, TheTiltIsTheOffsetFoldedIntoHalfTheBox) {
  EXPECT_EQ(lammps_tilt(0.0, 10.0), 0.0);
  EXPECT_EQ(lammps_tilt(3.0, 10.0), 3.0);
  EXPECT_EQ(lammps_tilt(5.0, 10.0), -5.0);
  EXPECT_EQ(lammps_tilt(7.5, 10.0), -2.5);
}

// The heart of the export: the triclinic box with the tilt sees every pair at the distance
// the Lees–Edwards minimum image gives, for offsets on both sides of L/2.
TEST(LammpsFiles, TheTiltedCellHasTheLeesEdwardsImages) {
  engine::Simulation sim(sheared_scene());
  const double length = sim.box().length();
  for (int round = 0; round < 6; ++round) {
    sim.advance(777);  // offsets 0.05·16·7.77·k mod 16: below and above L/2
    const double delta = sim.offset();
    const double tilt = lammps_tilt(delta, length);
    const engine::Particles& p = sim.particles();
    std::vector<double> xt(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      xt[i] = position_in_tilted_cell(p.x[i], p.y[i], tilt, length);
      const double lambda = (xt[i] - tilt * p.y[i] / length) / length;
      ASSERT_GE(lambda, -1e-15);
      ASSERT_LT(lambda, 1.0 + 1e-15);
      const double shift = (xt[i] - p.x[i]) / length;
      ASSERT_NEAR(shift, std::round(shift), 1e-12);
    }
    std::size_t close_pairs = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const engine::Separation le =
            sim.box().minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
        // LAMMPS's triclinic minimum image: first along b = (tilt, L), then along a = (L, 0).
        double dx = xt[j] - xt[i], dy = p.y[j] - p.y[i];
        const double nb = std::round(dy / length);
        dx -= nb * tilt;
        dy -= nb * length;
        dx -= length * std::round(dx / length);
        const double r_le = std::hypot(le.dx, le.dy), r_tri = std::hypot(dx, dy);
        if (r_le < 3.0 || r_tri < 3.0) {
          ++close_pairs;
          ASSERT_NEAR(r_le, r_tri, 1e-12) << "pair " << i << "," << j << " at offset " << delta;
          ASSERT_NEAR(le.dy, dy, 1e-12);
        }
      }
    EXPECT_GT(close_pairs, p.size());
  }
}

TEST(LammpsFiles, ADataFileOfAnUnshearedStateReadsBackBitForBit) {
  TempDir dir;
  engine::Scene scene = sheared_scene();
  scene.gamma_dot = 0.0;  // an orthogonal box
  engine::Simulation sim(scene);
  sim.advance(500);
  const Frame frame = frame_of(sim);
  {
    std::ofstream out(dir / "state.data");
    write_lammps_data(out, frame, "round trip");
  }
  const ImportedPacking packing = read_lammps_data(dir / "state.data");
  EXPECT_EQ(packing.box, 16.0);
  EXPECT_TRUE(packing.has_velocities);
  EXPECT_EQ(packing.hash.size(), 16u);
  const engine::Particles& p = sim.particles();
  ASSERT_EQ(packing.particles.size(), p.size());
  EXPECT_EQ(packing.particles.x, p.x);
  EXPECT_EQ(packing.particles.y, p.y);
  EXPECT_EQ(packing.particles.vx, p.vx);
  EXPECT_EQ(packing.particles.vy, p.vy);
  EXPECT_EQ(packing.particles.omega, p.omega);
  const std::string text = test_support::read_text(dir / "state.data");
  EXPECT_NE(text.find("Atoms # sphere"), std::string::npos);
  EXPECT_EQ(text.find("xy xz yz"), std::string::npos);  // no tilt line at offset 0
}

TEST(LammpsFiles, DumpAndExtendedXyzCarryTheTilt) {
  engine::Simulation sim(sheared_scene());
  sim.advance(1600);  // strain 0.8: Δ = 12.8, tilt −3.2
  const Frame frame = frame_of(sim);
  const double tilt = lammps_tilt(frame.offset, 16.0);
  ASSERT_NEAR(tilt, -3.2, 1e-9);
  std::ostringstream dump, xyz;
  write_lammps_dump(dump, frame, true);
  write_extxyz(xyz, frame);
  std::istringstream d(dump.str());
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(d, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 9 + sim.size());
  EXPECT_EQ(lines[0], "ITEM: TIMESTEP");
  EXPECT_EQ(lines[1], "1600");
  EXPECT_EQ(lines[4], "ITEM: BOX BOUNDS xy xz yz pp pp pp");
  double lo, hi, xy;
  std::istringstream(lines[5]) >> lo >> hi >> xy;
  EXPECT_EQ(xy, tilt);
  EXPECT_EQ(lo, tilt);  // xlo + min(0, xy)
  EXPECT_EQ(hi, 16.0);  // xhi + max(0, xy)
  EXPECT_EQ(lines[8], "ITEM: ATOMS id type x y z vx vy vz omegaz radius mass");
  double id, type, x, y, z, vx, vy, vz, omegaz;
  std::istringstream(lines[9]) >> id >> type >> x >> y >> z >> vx >> vy >> vz >> omegaz;
  EXPECT_EQ(y, sim.particles().y[0]);
  EXPECT_EQ(vx, sim.particles().vx[0]);
  EXPECT_EQ(omegaz, sim.particles().omega[0]);

  std::istringstream x2(xyz.str());
  std::getline(x2, line);
  EXPECT_EQ(line, std::to_string(sim.size()));
  std::getline(x2, line);
  double a1, a2, a3, b1, b2;
  ASSERT_EQ(std::sscanf(line.c_str(), "Lattice=\"%lf %lf %lf %lf %lf", &a1, &a2, &a3, &b1, &b2), 5)
      << line;
  EXPECT_EQ(a1, 16.0);
  EXPECT_EQ(b1, tilt);  // b = (tilt, L, 0): the image above
  EXPECT_EQ(b2, 16.0);
  EXPECT_NE(line.find("pbc=\"T T F\""), std::string::npos);
  EXPECT_NE(line.find("Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:omegaz:R:1"),
            std::string::npos);
  EXPECT_NE(line.find("step=1600"), std::string::npos);
}

// A valid file with one line changed must fail with the given words in the message.
struct BadFile {
  std::string name, from, to, expected;
};

void PrintTo(const BadFile& bad, std::ostream* out) {
  *out << bad.name;
}

class ReaderErrors : public ::testing::TestWithParam<BadFile> {};

const char* const kGoodFile = R"(a packing

3 atoms
1 atom types

0 10 xlo xhi
0 10 ylo yhi
-0.5 0.5 zlo zhi

Atoms # sphere

1 1 2 0.238 1 1 0
2 1 2 0.238 4 1 0
3 1 2 0.238 1 4 0

Velocities

1 0.1 0 0 0 0 0.5
2 0 0.2 0 0 0 0
3 0 0 0 0 0 -0.5
)";

TEST(LammpsFiles, TheGoodFileOfTheErrorTestsReads) {
  TempDir dir;
  test_support::write_text(dir / "good.data", kGoodFile);
  const ImportedPacking packing = read_lammps_data(dir / "good.data");
  ASSERT_EQ(packing.particles.size(), 3u);
  EXPECT_EQ(packing.particles.x[1], 4.0);
  EXPECT_EQ(packing.particles.vy[1], 0.2);
  EXPECT_EQ(packing.particles.omega[2], -0.5);
}

// The density column is read as a number and then left: a disk's mass is spinshear's, r² for
// radius r (physics.md §12), whatever density LAMMPS gave it. Densities of 0.238 and of 7.5,
// for disks of one size and with one disk of radius 1.4, give the same disks to the bit.
TEST(LammpsFiles, TheDensityColumnChangesNoDisk) {
  TempDir dir;
  auto read = [&](const std::string& name, const std::string& diameter, const char* density) {
    std::string text = kGoodFile;
    for (std::size_t at = text.find(" 0.238 "); at != std::string::npos;
         at = text.find(" 0.238 ", at + 1))
      text.replace(at, 7, std::string(" ") + density + " ");
    const std::string first = std::string("2 1 2 ") + density + " 4 1 0";
    text.replace(text.find(first), first.size(), "2 1 " + diameter + " " + density + " 4 1 0");
    test_support::write_text(dir / name, text);
    return read_lammps_data(dir / name).particles;
  };
  for (const std::string diameter : {"2", "2.8"}) {
    SCOPED_TRACE("diameter " + diameter);
    const engine::Particles light = read("light.data", diameter, "0.238"),
                            heavy = read("heavy.data", diameter, "7.5");
    for (auto field : engine::Particles::kFields) EXPECT_EQ(light.*field, heavy.*field);
    if (diameter == "2.8") {
      ASSERT_EQ(heavy.radius.size(), 3u);
      EXPECT_EQ(heavy.radius[1], 1.4);
      EXPECT_EQ(heavy.mass_of(1), engine::disk_mass(1.4));
    } else {
      EXPECT_TRUE(heavy.monodisperse());
      EXPECT_EQ(heavy.mass_of(1), engine::kMass);
    }
  }
}

TEST_P(ReaderErrors, NameTheFileAndWhatDoesNotFit) {
  const BadFile& bad = GetParam();
  std::string text = kGoodFile;
  const auto at = text.find(bad.from);
  ASSERT_NE(at, std::string::npos) << bad.from;
  text.replace(at, bad.from.size(), bad.to);
  TempDir dir;
  test_support::write_text(dir / "bad.data", text);
  try {
    read_lammps_data(dir / "bad.data");
    FAIL() << "read a file with " << bad.name;
  } catch (const InterchangeError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find((dir / "bad.data").string()), std::string::npos) << message;
    EXPECT_NE(message.find(bad.expected), std::string::npos) << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    LammpsFiles, ReaderErrors,
    ::testing::Values(
        BadFile{"OtherRadius", "2 1 2 0.238 4 1 0", "2 1 9 0.238 4 1 0",
                ":13: atom 2 has diameter 9: spinshear's disks have diameters in [0.5, 8]"},
        BadFile{"NonSquareBox", "0 10 ylo yhi", "0 12 ylo yhi", "the box is not square"},
        BadFile{"ThreeD", "3 1 2 0.238 1 4 0", "3 1 2 0.238 1 4 0.5", "must be 2D"},
        BadFile{"OutOfPlaneVelocity", "2 0 0.2 0 0 0 0", "2 0 0.2 0.1 0 0 0",
                "moves out of the plane"},
        BadFile{"WrongStyle", "Atoms # sphere", "Atoms # atomic", "atom_style atomic"},
        BadFile{"WrongColumns", "1 1 2 0.238 1 1 0", "1 1 1 1 0", "7 or 10 columns"},
        BadFile{"Overlap", "2 1 2 0.238 4 1 0", "2 1 2 0.238 2.7 1 0",
                "atoms 1 and 2 overlap by 0.29"},
        BadFile{"Tilt", "-0.5 0.5 zlo zhi", "-0.5 0.5 zlo zhi\n2 0 0 xy xz yz",
                "the box is tilted"},
        BadFile{"Count", "3 atoms", "4 atoms", "the header says 4 atoms"},
        BadFile{"NotANumber", "1 1 2 0.238 1 1 0", "1 1 2 0.238 one 1 0",
                "x 'one' is not a finite number"},
        BadFile{"DensityNotANumber", "3 1 2 0.238 1 4 0", "3 1 2 heavy 1 4 0",
                ":14: the density 'heavy' is not a finite number"}),
    test_support::by_name);

}  // namespace
}  // namespace spinshear::schema
