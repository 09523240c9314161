// No command overwrites a store it was not asked to write (issue 24, item 1): every command that
// writes a file for its user refuses a target that is a store (also through a link, also a
// campaign database) or one of its own inputs, and writes through a temporary file renamed into
// place, so that a write that fails leaves the old file whole and no temporary file behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using spinshear::test_support::ProcessOptions;
using spinshear::test_support::ProcessResult;
using spinshear::test_support::read_text;
using spinshear::test_support::run_spinshear;
using spinshear::test_support::TempDir;
using spinshear::test_support::write_text;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A complete run's store, a second of work.
fs::path make_store(const TempDir& dir, const std::string& name) {
  const fs::path store = dir / name;
  const ProcessResult r = run_spinshear(
      {"simulate", "--quiet", "--box", "10", "--gamma-dot", "0.05", "--warmup-strain", "0.01",
       "--measure-strain", "0.05", "--sample-interval", "5", "--db", store.string()},
      dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return store;
}

// The files of a folder whose names say they are temporary (".NAME.tmp-XXXXXX").
std::vector<std::string> temporaries(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder))
    if (contains(entry.path().filename().string(), ".tmp")) names.push_back(entry.path());
  return names;
}

// Refused as a usage error naming the option and the file; `victim` is byte for byte the same.
void expect_refused(const std::vector<std::string>& arguments, const TempDir& dir,
                    const fs::path& victim, const std::string& option, const std::string& why) {
  const std::string before = read_text(victim);
  const ProcessResult r = run_spinshear(arguments, dir.path());
  std::string typed;
  for (const auto& a : arguments) typed += a + " ";
  EXPECT_EQ(r.exit_code, 2) << typed << "\n" << r.err;
  EXPECT_TRUE(contains(r.err, option)) << typed << "\n" << r.err;
  EXPECT_TRUE(contains(r.err, why)) << typed << "\n" << r.err;
  EXPECT_EQ(read_text(victim), before) << typed << " changed " << victim;
  EXPECT_TRUE(temporaries(dir.path()).empty()) << typed;
}

TEST(OutputFiles, ExportRefusesToWriteOverAStoreItsInputOrALinkToOne) {
  TempDir dir;
  const fs::path store = make_store(dir, "s.sqlite");
  const fs::path other = make_store(dir, "other.sqlite");
  // The reproducer: --out the store itself truncated it to 0 bytes.
  expect_refused({"export", store.string(), "--format", "extxyz", "--out", store.string()}, dir,
                 store, "--out", "is a spinshear store");
  // Another store, and one reached through a symbolic link.
  expect_refused({"export", store.string(), "--format", "extxyz", "--out", other.string()}, dir,
                 other, "--out", "is a spinshear store");
  fs::create_symlink(other, dir / "link.xyz");
  expect_refused(
      {"export", store.string(), "--format", "lammps-dump", "--out", (dir / "link.xyz").string()},
      dir, other, "--out", "is a spinshear store");
  // Any SQLite database, and the journal of one.
  const fs::path foreign = dir / "foreign.db";
  ASSERT_EQ(std::system(("sqlite3 " + foreign.string() +
                         " 'CREATE TABLE t (x); INSERT INTO t "
                         "VALUES (1)'")
                            .c_str()),
            0);
  expect_refused({"export", store.string(), "--format", "extxyz", "--out", foreign.string()}, dir,
                 foreign, "--out", "an SQLite database");
  write_text(dir / "other.sqlite-wal", "");
  expect_refused({"export", store.string(), "--format", "extxyz", "--out",
                  (dir / "other.sqlite-wal").string()},
                 dir, other, "--out", "belongs to a spinshear store");
  // A folder and a device are no files to write.
  expect_refused({"export", store.string(), "--format", "extxyz", "--out", dir.path().string()},
                 dir, store, "--out", "is a folder");
  expect_refused({"export", store.string(), "--format", "extxyz", "--out", "/dev/null"}, dir, store,
                 "--out", "not a regular file");
  // A file that is not a store is replaced whole, and a link to it keeps pointing at it.
  write_text(dir / "frames.xyz", "old\n");
  fs::create_symlink(dir / "frames.xyz", dir / "frames-link.xyz");
  const ProcessResult ok = run_spinshear(
      {"export", store.string(), "--format", "extxyz", "--out", (dir / "frames-link.xyz").string()},
      dir.path());
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::is_symlink(dir / "frames-link.xyz"));
  EXPECT_TRUE(contains(read_text(dir / "frames.xyz"), "Lattice="));
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

TEST(OutputFiles, ExportRefusesACampaignDatabase) {
  TempDir dir;
  const fs::path campaign = dir / "tiny.toml";
  write_text(campaign,
             "[campaign]\nname = \"tiny\"\nseed = 3\n[scene]\nbox = 10.0\nwarmup_strain = 0.01\n"
             "measure_strain = 0.05\nsample_interval = 5\n[grid]\nnu = [0.5]\nmu = [0.3]\n"
             "gamma_dot = [0.05]\n");
  const ProcessResult run =
      run_spinshear({"run", campaign.string(), "--quiet", "--jobs", "1"}, dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const fs::path database = dir / "tiny.runs" / "campaign.sqlite";
  ASSERT_TRUE(fs::exists(database));
  expect_refused({"export", database.string(), "--format", "extxyz", "--out", database.string()},
                 dir, database, "--out", "is a spinshear store");
}

TEST(OutputFiles, PlanWriteRefusesAStoreAndItsOwnInputs) {
  TempDir dir;
  const fs::path store = make_store(dir, "db.sqlite");
  const fs::path campaign = dir / "c.toml";
  write_text(campaign, read_text(fs::path(SPINSHEAR_CAMPAIGNS_DIR) / "demo.toml"));
  const fs::path model = dir / "accuracy-model.toml";
  write_text(model, read_text(fs::path(SPINSHEAR_CAMPAIGNS_DIR) / "accuracy-model.toml"));
  // The reproducer: the store was replaced with TOML.
  expect_refused(
      {"plan", campaign.string(), "--tolerance", "5%", "--summary", "--write", store.string()}, dir,
      store, "--write", "is a spinshear store");
  // The campaign file it reads, a hard link to it, and the accuracy model.
  expect_refused(
      {"plan", campaign.string(), "--tolerance", "5%", "--summary", "--write", campaign.string()},
      dir, campaign, "--write", "is the same file as the input");
  fs::create_hard_link(campaign, dir / "hard.toml");
  expect_refused({"plan", campaign.string(), "--tolerance", "5%", "--summary", "--write",
                  (dir / "hard.toml").string()},
                 dir, campaign, "--write", "is the same file as the input");
  expect_refused(
      {"plan", campaign.string(), "--tolerance", "5%", "--summary", "--write", model.string()}, dir,
      model, "--write", "is the same file as the input");
  // A new file is written, and the campaign it holds loads.
  const fs::path proposed = dir / "proposed.toml";
  const ProcessResult ok = run_spinshear(
      {"plan", campaign.string(), "--tolerance", "5%", "--summary", "--write", proposed.string()},
      dir.path());
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const ProcessResult reread =
      run_spinshear({"plan", proposed.string(), "--rate", "1e6", "--summary"}, dir.path());
  EXPECT_EQ(reread.exit_code, 0) << reread.err;
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

TEST(OutputFiles, ReportRefusesToWriteOverTheStoresItReads) {
  TempDir dir;
  const fs::path store = make_store(dir, "s.sqlite");
  expect_refused({"report", "cost", store.string(), "--out", (dir / "t").string(), "--markdown",
                  store.string()},
                 dir, store, "--markdown", "is a spinshear store");
  expect_refused({"report", "cost", store.string(), "--out", (dir / "t").string(), "--write-model",
                  store.string()},
                 dir, store, "--write-model", "is a spinshear store");
}

// A write that fails half-way (here the file-size limit, as a full disk would) leaves the file
// that was there whole and no temporary file beside it.
TEST(OutputFiles, AFailedWriteLeavesTheOldFileWholeAndNoTemporaryFile) {
  TempDir dir;
  const fs::path store = make_store(dir, "s.sqlite");
  const fs::path out = dir / "frames.dump";
  write_text(out, "the previous export\n");
  ProcessOptions limited;
  limited.file_size_limit = 200;  // the dump of 20 disks is larger
  const ProcessResult r =
      run_spinshear({"export", store.string(), "--format", "lammps-dump", "--out", out.string()},
                    dir.path(), limited);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "--out " + out.string() + ": writing failed")) << r.err;
  EXPECT_EQ(read_text(out), "the previous export\n");
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

}  // namespace
