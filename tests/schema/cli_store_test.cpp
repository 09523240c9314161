// spinshear simulate --db as a user runs it: a real subprocess, killed with SIGKILL at random
// moments and rerun, must finish with the store an uninterrupted run writes; bad files, a
// read-only folder and a full disk give a clear error naming the file, exit non-zero and leave
// what was stored intact.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <random>
#include <set>
#include <thread>

#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::dump;
using test_support::ProcessOptions;
using test_support::ProcessResult;
using test_support::run_spinshear;
using test_support::scalar;
using test_support::TempDir;

using Clock = std::chrono::steady_clock;

// A run of about a second in the release build: 89 disks, 160k steps, every record.
std::vector<std::string> long_run(const std::filesystem::path& db,
                                  const std::string& checkpoint_every) {
  return {"simulate",
          "--db",
          db.string(),
          "--record",
          "collisions,samples,gr",
          "--box",
          "20",
          "--gamma-dot",
          "1e-2",
          "--warmup-strain",
          "0.5",
          "--measure-strain",
          "15",
          "--sample-every",
          "20",
          "--seed",
          "5",
          "--checkpoint-every",
          checkpoint_every,
          "--checkpoint-seconds",
          "0"};
}

std::vector<std::string> short_run(const std::filesystem::path& db) {
  return {"simulate",
          "--quiet",
          "--db",
          db.string(),
          "--record",
          "all",
          "--box",
          "20",
          "--gamma-dot",
          "1e-2",
          "--warmup-strain",
          "0.5",
          "--measure-strain",
          "1",
          "--sample-every",
          "20",
          "--checkpoint-every",
          "400"};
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
  SCOPED_TRACE("random seed " + std::to_string(seed) + ", reference run " +
               std::to_string(seconds) + " s");
  std::mt19937 random(seed);
  // Each kill lands within the first third of the run's duration, so several land mid-run
  // before the work is done: at start-up, during the warm-up, in a transaction, anywhere.
  std::uniform_real_distribution<double> moment(0.0, seconds / 3.0);
  const auto file = dir / "killed.sqlite";
  int killed = 0, resumed = 0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    test_support::Process p(long_run(file, "500"), dir.path());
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
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
}

TEST(CliStore, SigtermSavesACheckpointAndTheRerunFinishesIdentically) {
  TempDir dir;
  const auto reference = dir / "reference.sqlite";
  const auto start = Clock::now();
  ASSERT_EQ(run_spinshear(long_run(reference, "0"), dir.path()).exit_code, 0);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();

  const auto file = dir / "stopped.sqlite";
  test_support::Process p(long_run(file, "0"), dir.path());  // no checkpoint but the one on SIGTERM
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
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
}

// Issue 24, item 5: two identical runs write the same bytes. Every row of every table is equal
// to the bit (the checkpoint's engine state too) but the clock's columns; with those set alike
// in both files by the same statement, the whole files are equal byte for byte.
TEST(CliStore, TwoIdenticalRunsGiveTheSameStoreByteForByte) {
  TempDir dir;
  const auto a = dir / "a.sqlite", b = dir / "b.sqlite";
  for (const auto& file : {a, b}) {
    const ProcessResult r = run_spinshear(short_run(file), dir.path());
    ASSERT_EQ(r.exit_code, 0) << describe(r);
  }
  const auto rows = test_support::every_row(a, test_support::kClockColumns);
  EXPECT_GT(std::count_if(rows.begin(), rows.end(),
                          [](const std::string& row) { return row.find("|x") != row.npos; }),
            0)
      << "the final checkpoint's engine state is among the rows compared";
  EXPECT_EQ(test_support::every_row(b, test_support::kClockColumns), rows);

  for (const auto& file : {a, b})
    test_support::raw_execute(
        file,
        "UPDATE runs SET started_at = '', finished_at = '', wall_seconds = 0, cpu_seconds = 0, "
        "particle_steps_per_second = 0; UPDATE run_segments SET finished_at = ''; "
        "UPDATE checkpoints SET saved_at = ''");
  const std::string bytes_a = test_support::read_text(a), bytes_b = test_support::read_text(b);
  ASSERT_EQ(bytes_a.size(), bytes_b.size());
  std::size_t differ = 0, first = bytes_a.size();
  for (std::size_t k = 0; k < bytes_a.size(); ++k)
    if (bytes_a[k] != bytes_b[k]) {
      ++differ;
      first = std::min(first, k);
    }
  EXPECT_EQ(differ, 0u) << "bytes differ, the first at offset " << first;
}

// Issue 24, item 5: a run killed inside its window and run again holds, to the bit, every row
// of the run made in one go (the final checkpoint's engine state too) but the clock's columns
// and the count of sessions. `run` gives the command for a store (checkpoints every 500 steps).
void expect_a_killed_and_resumed_run_to_hold_every_row(
    const std::function<std::vector<std::string>(const std::filesystem::path&)>& run) {
  TempDir dir;
  const auto reference = dir / "reference.sqlite";
  const ProcessResult clean = run_spinshear(run(reference), dir.path());
  ASSERT_EQ(clean.exit_code, 0) << describe(clean);

  const auto file = dir / "killed.sqlite";
  const std::uint64_t warmup = std::stoull(scalar(reference, "SELECT warmup_steps FROM runs"));
  {
    test_support::Process p(run(file), dir.path());
    // Killed once a checkpoint inside the window is committed: collisions are open there.
    auto checkpointed_in_window = [&] {
      try {
        const std::string step = scalar(file, "SELECT step FROM checkpoints");
        return !step.empty() && std::stoull(step) > warmup;
      } catch (const std::runtime_error&) {
        return false;  // not yet a store
      }
    };
    const auto end = Clock::now() + std::chrono::seconds(60);
    while (!checkpointed_in_window() && Clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    p.signal_it(SIGKILL);
    const ProcessResult killed = p.wait();
    ASSERT_EQ(killed.signal, SIGKILL) << describe(killed);
  }
  EXPECT_EQ(scalar(file, "SELECT status FROM runs"), "running");
  const ProcessResult rest = run_spinshear(run(file), dir.path());
  ASSERT_EQ(rest.exit_code, 0) << describe(rest);
  EXPECT_NE(rest.err.find("resuming run"), std::string::npos) << describe(rest);
  EXPECT_EQ(scalar(file, "SELECT sessions FROM runs"), "2");

  std::vector<std::string> skip = test_support::kClockColumns;
  skip.emplace_back("sessions");
  EXPECT_EQ(test_support::every_row(file, skip), test_support::every_row(reference, skip));
}

TEST(CliStore, AKilledAndResumedRunHoldsEveryRowOfTheRunMadeInOneGo) {
  expect_a_killed_and_resumed_run_to_hold_every_row(
      [](const std::filesystem::path& db) { return long_run(db, "500"); });
}

// Issue 29's done-when at a small size: disks of two sizes with the tangential spring at
// ν = 0.8 (69 disks, 150,000 steps, about a second), whose stores hold the radii and each
// collision's spring energy, and whose checkpoint holds the contacts' memory.
TEST(CliStore, AKilledAndResumedBidisperseSpringRunHoldsEveryRowOfTheRunMadeInOneGo) {
  expect_a_killed_and_resumed_run_to_hold_every_row([](const std::filesystem::path& db) {
    return std::vector<std::string>{"simulate",
                                    "--db",
                                    db.string(),
                                    "--record",
                                    "collisions,samples,gr",
                                    "--box",
                                    "20",
                                    "--nu",
                                    "0.8",
                                    "--gamma-dot",
                                    "5e-3",
                                    "--tangential",
                                    "spring",
                                    "--size-distribution",
                                    "bidisperse,ratio=1.4,fraction=0.5",
                                    "--warmup-strain",
                                    "0.5",
                                    "--measure-strain",
                                    "7",
                                    "--sample-every",
                                    "20",
                                    "--seed",
                                    "5",
                                    "--checkpoint-every",
                                    "500",
                                    "--checkpoint-seconds",
                                    "0"};
  });
}

TEST(CliStore, JsonNamesTheRunAndTheStoreAndARerunReadsItBack) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  auto arguments = short_run(file);
  arguments.push_back("--json");
  const ProcessResult first = run_spinshear(arguments, dir.path());
  ASSERT_EQ(first.exit_code, 0) << describe(first);
  EXPECT_NE(first.out.find("\"run_id\": \"" + scalar(file, "SELECT run_id FROM runs") + "\""),
            std::string::npos)
      << first.out;
  EXPECT_NE(first.out.find("\"outcome\": \"completed\""), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("\"collisions\": " + scalar(file, "SELECT count(*) FROM collisions")),
            std::string::npos)
      << first.out;
  const auto stored = test_support::results_of(file);
  const ProcessResult second = run_spinshear(arguments, dir.path());
  ASSERT_EQ(second.exit_code, 0) << describe(second);
  EXPECT_NE(second.out.find("\"outcome\": \"already_complete\""), std::string::npos) << second.out;
  const auto sigma = [](const std::string& json) {
    return json.substr(json.find("\"sigma_plus\""));
  };
  EXPECT_EQ(sigma(second.out).substr(0, 200), sigma(first.out).substr(0, 200));
  EXPECT_EQ(test_support::results_of(file), stored);
}

TEST(CliStore, RecordingCollisionsWithoutAStoreIsAnError) {
  TempDir dir;
  const ProcessResult r =
      run_spinshear({"simulate", "--quiet", "--box", "12", "--record", "collisions"}, dir.path());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--record"), std::string::npos) << describe(r);
  EXPECT_NE(r.err.find("--db"), std::string::npos) << describe(r);
  const ProcessResult bad =
      run_spinshear({"simulate", "--quiet", "--box", "12", "--record", "colisions"}, dir.path());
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
       [](const auto& f) { test_support::write_text(f, "a spreadsheet, perhaps\n1,2,3\n"); },
       "not an SQLite database"},
      {"other-app.sqlite",
       [](const auto& f) {
         test_support::raw_execute(f, "CREATE TABLE t (x); INSERT INTO t VALUES (42)");
       },
       "not a spinshear store"},
      {"newer.sqlite",
       [&dir](const auto& f) {
         ASSERT_EQ(run_spinshear(short_run(f), dir.path()).exit_code, 0);
         test_support::raw_execute(f, "PRAGMA user_version = 1000");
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
    const std::string bytes = test_support::read_text(file);
    bool ours = false;
    try {
      ours = scalar(file, "PRAGMA application_id") == std::to_string(kApplicationId);
    } catch (const std::runtime_error&) {
      // not an SQLite file at all
    }
    const auto rows = ours ? test_support::results_of(file) : std::vector<std::string>{};
    const ProcessResult r = run_spinshear(short_run(file), dir.path());
    EXPECT_NE(r.exit_code, 0) << describe(r);
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << describe(r);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << describe(r);
    EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << describe(r);
    if (ours && c.message != std::string("newer spinshear")) {
      // A store of ours is opened in WAL mode and leaves it at close, which rewrites two
      // header bytes and its change counter: every row stays as it was.
      EXPECT_EQ(test_support::results_of(file), rows);
      EXPECT_EQ(scalar(file, "PRAGMA integrity_check"), "ok");
    } else {
      EXPECT_EQ(test_support::read_text(file), bytes) << "the file must be left exactly as it was";
    }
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
  const auto stored = test_support::results_of(existing);
  std::filesystem::permissions(
      folder, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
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

  // The complete run is read back from the archive, as tables and fit read it.
  const ProcessResult again = run_spinshear(short_run(existing), dir.path(), unprivileged);
  EXPECT_EQ(again.exit_code, 0) << describe(again);
  EXPECT_NE(again.out.find("stored earlier; nothing was run"), std::string::npos)
      << describe(again);
  const auto tables = dir / "tables";  // where the unprivileged user may write the tables
  std::filesystem::create_directory(tables);
  std::filesystem::permissions(tables, std::filesystem::perms::all);
  for (const std::vector<std::string>& reader :
       {std::vector<std::string>{"tables", existing.string(), "--out", tables.string()},
        std::vector<std::string>{"fit", existing.string()}}) {
    SCOPED_TRACE(reader.front());
    const ProcessResult read = run_spinshear(reader, dir.path(), unprivileged);
    EXPECT_EQ(read.exit_code, 0) << describe(read);
    EXPECT_EQ(read.err.find("readonly"), std::string::npos) << describe(read);
  }
  auto other_run = short_run(existing);
  other_run.insert(other_run.end(), {"--seed", "2"});
  const ProcessResult other = run_spinshear(other_run, dir.path(), unprivileged);
  EXPECT_NE(other.exit_code, 0) << describe(other);
  EXPECT_NE(other.err.find(existing.string()), std::string::npos) << describe(other);
  EXPECT_NE(other.err.find("holds another run"), std::string::npos) << describe(other);
  EXPECT_EQ(std::filesystem::directory_iterator(folder)->path(), existing) << "no -wal, no -shm";
  EXPECT_EQ(test_support::results_of(existing), stored);
}

TEST(CliStore, TwoSimulateOnOneStoreTheSecondIsRefusedAndTheFirstCompletes) {
  // The scenario in a small box: the second process used to fail on a UNIQUE
  // constraint after the first had finished and mark the complete run failed.
  TempDir dir;
  const auto file = dir / "x.sqlite";
  test_support::Process first(long_run(file, "5000"), dir.path());
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (!store_writer(file) && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(store_writer(file).has_value()) << "the first simulate never opened its store";
  const ProcessResult second = run_spinshear(long_run(file, "5000"), dir.path());
  const ProcessResult done = first.wait();
  ASSERT_EQ(done.exit_code, 0) << describe(done);
  EXPECT_EQ(second.exit_code, 1) << describe(second);
  EXPECT_NE(second.err.find(file.string() + ": the store is being written by process " +
                            std::to_string(first.pid())),
            std::string::npos)
      << describe(second);
  EXPECT_EQ(scalar(file, "SELECT status || '|' || sessions FROM runs"), "complete|1");
  // A rerun finds the run complete: nothing is simulated again.
  const ProcessResult rerun = run_spinshear(long_run(file, "5000"), dir.path());
  EXPECT_EQ(rerun.exit_code, 0) << describe(rerun);
  EXPECT_NE(rerun.err.find("already holds the complete run"), std::string::npos) << describe(rerun);
}

TEST(CliStore, ADeviceIsNotARegularFileAndARefusedRunLeavesNoFile) {
  TempDir dir;
  const ProcessResult null = run_spinshear(short_run("/dev/null"), dir.path());
  EXPECT_NE(null.exit_code, 0) << describe(null);
  EXPECT_NE(null.err.find("/dev/null: is not a regular file"), std::string::npos) << describe(null);
  EXPECT_EQ(null.err.find("full"), std::string::npos) << describe(null);
  // A run refused for its size (before or after its store was created) leaves no file behind.
  const auto huge = dir / "huge.sqlite";
  auto too_many = short_run(huge);
  *(std::find(too_many.begin(), too_many.end(), "--box") + 1) = "1e308";
  const ProcessResult overflow = run_spinshear(too_many, dir.path());
  EXPECT_NE(overflow.exit_code, 0) << describe(overflow);
  EXPECT_NE(overflow.err.find("--box"), std::string::npos) << describe(overflow);
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    EXPECT_FALSE(std::filesystem::exists(huge.string() + suffix)) << suffix << describe(overflow);
  // A scene that cannot be placed is stored as failed, with no -wal or -shm beside it.
  const auto file = dir / "dense.sqlite";
  auto dense = short_run(file);
  dense.insert(dense.end(), {"--nu", "0.89"});
  const ProcessResult refused = run_spinshear(dense, dir.path());
  EXPECT_NE(refused.exit_code, 0) << describe(refused);
  for (const char* suffix : {"-wal", "-shm", "-journal"})
    EXPECT_FALSE(std::filesystem::exists(file.string() + suffix)) << suffix << describe(refused);
}

TEST(CliMessages, ThePlacementHintFitsTheNuAskedAndItsBoxPlaces) {
  TempDir dir;
  std::set<std::string> hints;
  for (const char* nu : {"0.85", "0.88"}) {
    SCOPED_TRACE(nu);
    const std::vector<std::string> tight = {"simulate",
                                            "--quiet",
                                            "--nu",
                                            nu,
                                            "--box",
                                            "10",
                                            "--gamma-dot",
                                            "1e-2",
                                            "--warmup-strain",
                                            "0",
                                            "--measure-strain",
                                            "0.01"};
    const ProcessResult refused = run_spinshear(tight, dir.path());
    ASSERT_NE(refused.exit_code, 0) << describe(refused);
    const std::string lead = std::string("nu = ") + nu + " fits a lattice at L = ";
    const auto at = refused.err.find(lead);
    ASSERT_NE(at, std::string::npos) << describe(refused);
    const std::string box = refused.err.substr(
        at + lead.size(), refused.err.find(' ', at + lead.size()) - at - lead.size());
    hints.insert(box);
    auto placed = tight;
    placed[5] = box;  // the box the hint names
    const ProcessResult ok = run_spinshear(placed, dir.path());
    EXPECT_EQ(ok.exit_code, 0) << "L = " << box << ": " << describe(ok);
  }
  EXPECT_EQ(hints.size(), 2u) << "each nu gets its own box";
}

TEST(CliMessages, StatusOnAFolderThatIsNoCampaignSaysSo) {
  TempDir dir;
  const auto folder = dir / "photos";
  std::filesystem::create_directory(folder);
  const ProcessResult r = run_spinshear({"status", folder.string()}, dir.path());
  EXPECT_NE(r.exit_code, 0) << describe(r);
  EXPECT_NE(r.err.find(folder.string() + " is not a campaign folder"), std::string::npos)
      << describe(r);
  EXPECT_EQ(r.out.find("0 runs"), std::string::npos) << describe(r);
}

TEST(CliStore, AFullDiskStopsTheRunWithACleanErrorAndTheRerunCompletesIt) {
  TempDir dir;
  const auto reference = dir / "reference.sqlite";
  ASSERT_EQ(run_spinshear(long_run(reference, "500"), dir.path()).exit_code, 0);
  const auto file = dir / "full.sqlite";
  ProcessOptions small_disk;
  // Half the size of the complete store: past the schema and the first commits, short of the end.
  small_disk.file_size_limit = std::filesystem::file_size(reference) / 2;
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
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference));
}

}  // namespace
}  // namespace spinshear::schema
