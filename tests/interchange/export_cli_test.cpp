// `spinshear export` as a user runs it: the frames of a stored run into each format, and
// errors that say what to give instead.
#include <gtest/gtest.h>

#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/snapshot_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::read_text;
using test_support::run_spinshear;
using test_support::TempDir;

RunSpec exported_spec() {
  RunSpec spec = test_support::small_spec(0.6);
  spec.record = {false, false, false};
  spec.snapshot_every = 3000;
  return spec;
}

TEST(ExportCli, ListsAndWritesEveryFormat) {
  TempDir dir;
  const auto store = dir / "run.sqlite";
  const RunSpec spec = exported_spec();
  execute_run(spec, store);

  const auto list = run_spinshear({"export", store.string(), "--list"}, dir.path());
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("step\ttime\tstrain\tlees_edwards_offset\tfinal"), std::string::npos);
  EXPECT_NE(list.out.find("\n11000\t"), std::string::npos) << list.out;

  // The last frame as a data file, read back: the same particles as the stored frame.
  const auto data = dir / "last.data";
  const auto written = run_spinshear({"export", store.string(), "--run", spec.id().substr(0, 6),
                                      "--format", "lammps-data", "--out", data.string()},
                                     dir.path());
  ASSERT_EQ(written.exit_code, 0) << written.err;
  const std::string text = read_text(data);
  EXPECT_NE(text.find("Atoms # sphere"), std::string::npos);
  Store reader(store, {.read_only = true});
  const Frame last = read_frame(reader, 1, 11000);
  EXPECT_NE(text.find(" xy xz yz\n"), std::string::npos);  // sheared: the tilt line
  EXPECT_NE(text.find("\n1 1 2 0.238732414637843"), std::string::npos);

  // Every frame as a dump and as extended XYZ.
  const auto dump = dir / "all.dump";
  ASSERT_EQ(run_spinshear({"export", store.string(), "--frames", "all", "--format", "lammps-dump",
                           "--out", dump.string()},
                          dir.path())
                .exit_code,
            0);
  const std::string dump_text = read_text(dump);
  std::size_t frames = 0;
  for (auto at = dump_text.find("ITEM: TIMESTEP"); at != std::string::npos;
       at = dump_text.find("ITEM: TIMESTEP", at + 1))
    ++frames;
  EXPECT_EQ(frames, 4u);  // 3000, 6000, 9000 and the final 11000
  const auto xyz = dir / "some.xyz";
  ASSERT_EQ(run_spinshear({"export", store.string(), "--frames", "3000,9000-11000", "--format",
                           "extxyz", "--out", xyz.string()},
                          dir.path())
                .exit_code,
            0);
  const std::string xyz_text = read_text(xyz);
  EXPECT_NE(xyz_text.find("step=3000 "), std::string::npos);
  EXPECT_NE(xyz_text.find("step=9000 "), std::string::npos);
  EXPECT_NE(xyz_text.find("step=11000 "), std::string::npos);
  EXPECT_EQ(xyz_text.find("step=6000 "), std::string::npos);
  EXPECT_EQ(last.particles.size(), static_cast<std::size_t>(std::stoi(xyz_text)));
}

TEST(ExportCli, ErrorsSayWhatToGive) {
  TempDir dir;
  const auto store = dir / "run.sqlite";
  execute_run(exported_spec(), store);
  const auto out = (dir / "x.data").string();
  const auto many = run_spinshear(
      {"export", store.string(), "--frames", "all", "--format", "lammps-data", "--out", out},
      dir.path());
  EXPECT_NE(many.exit_code, 0);
  EXPECT_NE(many.err.find("lammps-data holds one frame, --frames chose 4"), std::string::npos)
      << many.err;
  const auto missing = run_spinshear(
      {"export", store.string(), "--frames", "4000", "--format", "extxyz", "--out", out},
      dir.path());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("its frames are at steps 3000, 6000, 9000, 11000"), std::string::npos)
      << missing.err;
  const auto unknown = run_spinshear(
      {"export", store.string(), "--run", "ffff", "--format", "extxyz", "--out", out}, dir.path());
  EXPECT_NE(unknown.err.find("--run ffff: no such run"), std::string::npos) << unknown.err;
  const auto format =
      run_spinshear({"export", store.string(), "--format", "pdb", "--out", out}, dir.path());
  EXPECT_NE(format.exit_code, 0);
  EXPECT_NE(format.err.find("--format"), std::string::npos) << format.err;
}

}  // namespace
}  // namespace spinshear::schema
