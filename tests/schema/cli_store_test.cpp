// spinshear simulate --db as a user runs it: a real subprocess, killed with SIGKILL at random
// moments and rerun, must finish with the store an uninterrupted run writes; bad files, a
// read-only folder and a full disk give a clear error naming the file, exit non-zero and leave
// what was stored intact.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>

#include "test_support.hpp"

namespace spinshear::schema {
namespace {

using testing::dump;
using testing::ProcessOptions;
using testing::ProcessResult;
using testing::run_spinshear;
using testing::scalar;
using testing::TempDir;

using Clock = std::chrono::steady_clock;

// A run of about a second in the release build: 89 disks, 160k steps, every record.
std::vector<std::string> long_run(const std::filesystem::path& db, const std::string& checkpoint_every) {
  return {"simulate", "--db", db.string(), "--record", "collisions,samples,gr", "--box", "20",
          "--gamma-dot", "1e-2", "--warmup-strain", "0.5", "--measure-strain", "15",
          "--sample-every", "20", "--seed", "5", "--checkpoint-every", checkpoint_every,
          "--checkpoint-seconds", "0"};
}

std::vector<std::string> short_run(const std::filesystem::path& db) {
  return {"simulate", "--quiet", "--db", db.string(), "--record", "all", "--box", "20",
          "--gamma-dot", "1e-2", "--warmup-strain", "0.5", "--measure-strain", "1",
          "--sample-every", "20", "--checkpoint-every", "400"};
}

std::string describe(const ProcessResult& r) {
  return "exit " + std::to_string(r.exit_code) + ", signal " + std::to_string(r.signal) +
         "\nstdout:\n" + r.out + "\nstderr:\n" + r.err;
}

TEST(CliStore, SigkillAtRandomMomentsThenRerunGivesTheUninterruptedStore) {
  TempDir dir;
  const auto reference = dir / "reference.sqlite";
  const auto start = Clock::now();
  const ProcessResult clean = run_spinshear(long_run(reference, "0"), dir.path());
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_EQ(clean.exit_code, 0) << describe(clean);
  ASSERT_EQ(scalar(reference, "SELECT status FROM runs"), "complete");

  const auto seed = std::random_device{}();
  SCOPED_TRACE("random seed " + std::to_string(seed) + ", reference run " + std::to_string(seconds) + " s");
  std::mt19937 random(seed);
  // Each kill lands within the first third of the run's duration, so several land mid-run
  // before the work is done: at start-up, during the warm-up, in a transaction, anywhere.
  std::uniform_real_distribution<double> moment(0.0, seconds / 3.0);
  const auto file = dir / "killed.sqlite";
  int killed = 0, resumed = 0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    testing::Process p(long_run(file, "500"), dir.path());
    std::this_thread::sleep_for(std::chrono::duration<double>(moment(random)));
    p.signal_it(SIGKILL);
    const ProcessResult r = p.wait();
    if (r.signal == SIGKILL) ++killed;
    if (r.err.find("resuming run") != std::string::npos) ++resumed;
    if (r.exit_code == 0) break;  // it finished before the kill
  }
  EXPECT_GE(killed, 3) << "the kills must interrupt the run several times";
  const ProcessResult last = run_spinshear(long_run(file, "500"), dir.path());
  ASSERT_EQ(last.exit_code, 0) << describe(last);
  if (last.err.find("resuming run") != std::string::npos) ++resumed;
  EXPECT_GE(resumed, 1) << "at least one rerun must have resumed from a checkpoint";
  EXPECT_GE(std::stoi(scalar(file, "SELECT sessions FROM runs")), 2);
  EXPECT_EQ(scalar(file, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(testing::results_of(file), testing::results_of(reference));
}

TEST(CliStore, SigtermSavesACheckpointAndTheRerunFinishesIdentically) {
  TempDir dir;
  const auto reference = dir / "reference.sqlite";
  const auto start = Clock::now();
  ASSERT_EQ(run_spinshear(long_run(reference, "0"), dir.path()).exit_code, 0);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();

  const auto file = dir / "stopped.sqlite";
  testing::Process p(long_run(file, "0"), dir.path());  // no checkpoint but the one on SIGTERM
  std::this_thread::sleep_for(std::chrono::duration<double>(0.4 * seconds));
  p.signal_it(SIGTERM);
  const ProcessResult stopped = p.wait();
  ASSERT_NE(stopped.exit_code, 0) << describe(stopped);
  EXPECT_NE(stopped.err.find("interrupted"), std::string::npos) << describe(stopped);
  EXPECT_NE(stopped.err.find("run the same command again"), std::string::npos) << describe(stopped);
  EXPECT_EQ(scalar(file, "SELECT status FROM runs"), "interrupted");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM checkpoints"), "1");

  const ProcessResult rest = run_spinshear(long_run(file, "0"), dir.path());
  ASSERT_EQ(rest.exit_code, 0) << describe(rest);
  EXPECT_NE(rest.err.find("resuming run"), std::string::npos) << describe(rest);
  EXPECT_EQ(testing::results_of(file), testing::results_of(reference));
}

TEST(CliStore, JsonNamesTheRunAndTheStoreAndARerunReadsItBack) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  auto arguments = short_run(file);
  arguments.push_back("--json");
  const ProcessResult first = run_spinshear(arguments, dir.path());
  ASSERT_EQ(first.exit_code, 0) << describe(first);
  EXPECT_NE(first.out.find("\"run_id\": \"" + scalar(file, "SELECT run_id FROM runs") + "\""),
            std::string::npos) << first.out;
  EXPECT_NE(first.out.find("\"outcome\": \"completed\""), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("\"collisions\": " + scalar(file, "SELECT count(*) FROM collisions")),
            std::string::npos) << first.out;
  const auto stored = testing::results_of(file);
  const ProcessResult second = run_spinshear(arguments, dir.path());
  ASSERT_EQ(second.exit_code, 0) << describe(second);
  EXPECT_NE(second.out.find("\"outcome\": \"already_complete\""), std::string::npos) << second.out;
  const auto sigma = [](const std::string& json) { return json.substr(json.find("\"sigma_plus\"")); };
  EXPECT_EQ(sigma(second.out).substr(0, 200), sigma(first.out).substr(0, 200));
  EXPECT_EQ(testing::results_of(file), stored);
}

TEST(CliStore, RecordingCollisionsWithoutAStoreIsAnError) {
  TempDir dir;
  const ProcessResult r = run_spinshear({"simulate", "--quiet", "--box", "12", "--record", "collisions"}, dir.path());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--record"), std::string::npos) << describe(r);
  EXPECT_NE(r.err.find("--db"), std::string::npos) << describe(r);
  const ProcessResult bad = run_spinshear({"simulate", "--quiet", "--box", "12", "--record", "colisions"}, dir.path());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("unknown record 'colisions'"), std::string::npos) << describe(bad);
}

struct BadFile {
  const char* name;
  std::function<void(const std::filesystem::path&)> make;
  const char* message;
};

TEST(CliStore, BadFilesAreRefusedByNameAndLeftIntact) {
  TempDir dir;
  const std::vector<BadFile> cases = {
      {"not-sqlite.sqlite",
       [](const auto& f) { testing::write_text(f, "a spreadsheet, perhaps\n1,2,3\n"); },
       "not an SQLite database"},
      {"other-app.sqlite",
       [](const auto& f) { testing::raw_execute(f, "CREATE TABLE t (x); INSERT INTO t VALUES (42)"); },
       "not a spinshear store"},
      {"newer.sqlite",
       [&dir](const auto& f) {
         ASSERT_EQ(run_spinshear(short_run(f), dir.path()).exit_code, 0);
         testing::raw_execute(f, "PRAGMA user_version = 1000");
       },
       "newer spinshear"},
      {"other-run.sqlite",
       [&dir](const auto& f) {
         auto arguments = short_run(f);
         arguments.insert(arguments.end(), {"--mu", "0.8"});
         ASSERT_EQ(run_spinshear(arguments, dir.path()).exit_code, 0);
       },
       "holds another run"},
  };
  for (const BadFile& c : cases) {
    SCOPED_TRACE(c.name);
    const auto file = dir / c.name;
    c.make(file);
    const std::string bytes = testing::read_text(file);
    const ProcessResult r = run_spinshear(short_run(file), dir.path());
    EXPECT_NE(r.exit_code, 0) << describe(r);
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << describe(r);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << describe(r);
    EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << describe(r);
    EXPECT_EQ(testing::read_text(file), bytes) << "the file must be left exactly as it was";
  }
  // The other run's collisions are still there and readable.
  EXPECT_GT(std::stoi(scalar(dir / "other-run.sqlite", "SELECT count(*) FROM collisions")), 0);
  EXPECT_EQ(scalar(dir / "other-app.sqlite", "SELECT x FROM t"), "42");
}

TEST(CliStore, AReadOnlyFolderIsAClearErrorAndItsStoreStaysIntact) {
  TempDir dir;
  const auto folder = dir / "results";
  std::filesystem::create_directory(folder);
  const auto existing = folder / "done.sqlite";
  ASSERT_EQ(run_spinshear(short_run(existing), dir.path()).exit_code, 0);
  const auto stored = testing::results_of(existing);
  std::filesystem::permissions(folder, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
                                           std::filesystem::perms::group_read | std::filesystem::perms::group_exec |
                                           std::filesystem::perms::others_read | std::filesystem::perms::others_exec);
  ProcessOptions unprivileged;
  unprivileged.drop_privileges = true;  // root writes anywhere: test as an ordinary user

  const auto fresh = folder / "new.sqlite";
  const ProcessResult r = run_spinshear(short_run(fresh), dir.path(), unprivileged);
  EXPECT_NE(r.exit_code, 0) << describe(r);
  EXPECT_NE(r.err.find(fresh.string()), std::string::npos) << describe(r);
  EXPECT_NE(r.err.find("folder"), std::string::npos) << describe(r);
  EXPECT_FALSE(std::filesystem::exists(fresh));

  auto other_run = short_run(existing);
  other_run.insert(other_run.end(), {"--seed", "2"});
  for (const auto& arguments : {short_run(existing), other_run}) {
    const ProcessResult again = run_spinshear(arguments, dir.path(), unprivileged);
    EXPECT_NE(again.exit_code, 0) << describe(again);
    EXPECT_NE(again.err.find(existing.string()), std::string::npos) << describe(again);
    EXPECT_TRUE(again.err.find("read-only") != std::string::npos ||
                again.err.find("folder") != std::string::npos)
        << describe(again);
  }
  EXPECT_EQ(testing::results_of(existing), stored);
}

TEST(CliStore, AFullDiskStopsTheRunWithACleanErrorAndTheRerunCompletesIt) {
  TempDir dir;
  const auto reference = dir / "reference.sqlite";
  ASSERT_EQ(run_spinshear(long_run(reference, "500"), dir.path()).exit_code, 0);
  const auto file = dir / "full.sqlite";
  ProcessOptions small_disk;
  small_disk.file_size_limit = 480 * 1024;  // bytes any file of the process may reach
  const ProcessResult full = run_spinshear(long_run(file, "500"), dir.path(), small_disk);
  ASSERT_NE(full.exit_code, 0) << describe(full);
  EXPECT_EQ(full.signal, 0) << describe(full);
  EXPECT_NE(full.err.find(file.string()), std::string::npos) << describe(full);
  EXPECT_NE(full.err.find("is full"), std::string::npos) << describe(full);
  EXPECT_EQ(full.err.find("terminate called"), std::string::npos) << describe(full);

  // What was committed before is readable and is the beginning of the complete run.
  EXPECT_EQ(scalar(file, "PRAGMA integrity_check"), "ok");
  const auto partial = dump(file, "SELECT * FROM collisions ORDER BY collision_id");
  const auto complete = dump(reference, "SELECT * FROM collisions ORDER BY collision_id");
  ASSERT_GT(partial.size(), 0u);
  ASSERT_LT(partial.size(), complete.size());
  EXPECT_TRUE(std::equal(partial.begin(), partial.end(), complete.begin()));

  const ProcessResult rest = run_spinshear(long_run(file, "500"), dir.path());
  ASSERT_EQ(rest.exit_code, 0) << describe(rest);
  EXPECT_EQ(testing::results_of(file), testing::results_of(reference));
}

}  // namespace
}  // namespace spinshear::schema
