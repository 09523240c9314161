// Packing a completed run store (schema/pack_store.hpp): the same rows, every value the same
// bits, in fewer pages; and a store that is not the run's alone, or that another connection
// has open, is left exactly as it was.
#include "spinshear/schema/pack_store.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/store.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

namespace fs = std::filesystem;
using test_support::every_row;
using test_support::scalar;
using test_support::TempDir;

RunResult run_unpacked(const RunSpec& spec, const fs::path& file) {
  ExecuteOptions options;
  options.pack_store = false;
  return execute_run(spec, file, options);
}

TEST(PackStore, APackedStoreHoldsTheSameRowsInFewerPages) {
  TempDir dir;
  const fs::path unpacked = dir / "unpacked.sqlite", packed = dir / "packed.sqlite";
  const RunSpec spec = test_support::small_spec(3.0);
  ASSERT_FALSE(run_unpacked(spec, unpacked).packed.has_value());
  fs::copy_file(unpacked, packed);
  PackOutcome outcome;
  {
    Store store(packed);
    outcome = pack_run_store(store);
  }
  ASSERT_TRUE(outcome.packed.has_value()) << outcome.skipped;
  EXPECT_EQ(outcome.packed->bytes_before, fs::file_size(unpacked));
  EXPECT_EQ(outcome.packed->bytes_after, fs::file_size(packed));
  EXPECT_LT(fs::file_size(packed), fs::file_size(unpacked));
  EXPECT_FALSE(fs::exists(packed.string() + ".packing"));

  // Clock columns included; EXPECT_TRUE, since a failure would print every row.
  EXPECT_TRUE(every_row(packed, {}) == every_row(unpacked, {}));
  for (const char* pragma : {"user_version", "application_id", "page_size"})
    EXPECT_EQ(scalar(packed, std::string("PRAGMA ") + pragma),
              scalar(unpacked, std::string("PRAGMA ") + pragma))
        << pragma;
  EXPECT_EQ(scalar(packed, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar(packed, "PRAGMA freelist_count"), "0");
  // The collision rows' pages are full, where appending left about a tenth of each free.
  const std::string unused =
      "SELECT CAST(1000 * sum(unused) / sum(pgsize) AS INTEGER) FROM dbstat "
      "WHERE name = 'collision_rows'";
  EXPECT_LT(std::stoi(scalar(packed, unused)), 20);
  EXPECT_GT(std::stoi(scalar(unpacked, unused)), 50);
}

TEST(PackStore, ACompletedRunPacksItsStoreAndChangesNoResult) {
  TempDir dir;
  const RunSpec spec = test_support::small_spec();
  const RunResult unpacked = run_unpacked(spec, dir / "a.sqlite");
  std::vector<std::string> notices;
  ExecuteOptions options;
  options.on_notice = [&notices](const std::string& text) { notices.push_back(text); };
  const RunResult packed = execute_run(spec, dir / "b.sqlite", options);
  ASSERT_TRUE(packed.packed.has_value());
  EXPECT_EQ(packed.packed->bytes_after, fs::file_size(dir / "b.sqlite"));
  ASSERT_FALSE(notices.empty());
  EXPECT_NE(notices.back().find("packed " + (dir / "b.sqlite").string()), std::string::npos)
      << notices.back();
  EXPECT_TRUE(every_row(dir / "b.sqlite", test_support::kClockColumns) ==
              every_row(dir / "a.sqlite", test_support::kClockColumns));
  EXPECT_EQ(packed.collisions, unpacked.collisions);
  EXPECT_EQ(packed.summary.observables[0].mean, unpacked.summary.observables[0].mean);

  // Run again, it is read back as it is; grown, it equals the longer run made in one go.
  EXPECT_EQ(execute_run(spec, dir / "b.sqlite").outcome, RunOutcome::already_complete);
  const RunSpec longer = test_support::small_spec(1.5);
  ASSERT_EQ(execute_run(longer, dir / "b.sqlite").outcome, RunOutcome::completed);
  ASSERT_EQ(execute_run(longer, dir / "c.sqlite").outcome, RunOutcome::completed);
  const std::string rows = "SELECT * FROM collisions ORDER BY collision_id";
  EXPECT_TRUE(test_support::dump(dir / "b.sqlite", rows) ==
              test_support::dump(dir / "c.sqlite", rows));
}

TEST(PackStore, AStoreOfTwoRunsIsLeftAsItIs) {
  TempDir dir;
  const fs::path file = dir / "shared.sqlite";
  run_unpacked(test_support::small_spec(), file);
  // A run store holds one run (execute_run refuses another), so the second is put in by plain
  // SQL, as a user sharing one file among runs might have.
  test_support::raw_execute(file,
                            "CREATE TEMP TABLE copied AS SELECT * FROM runs; UPDATE copied SET "
                            "run = run + 1, run_id = 'other', canonical = canonical || ' other'; "
                            "INSERT INTO runs SELECT * FROM copied");
  const std::vector<std::string> rows = every_row(file, {});
  const auto size = fs::file_size(file);
  PackOutcome outcome;
  {
    Store store(file);
    outcome = pack_run_store(store);
  }
  EXPECT_FALSE(outcome.packed.has_value());
  EXPECT_EQ(outcome.skipped, "it holds 2 runs");
  EXPECT_EQ(fs::file_size(file), size);
  EXPECT_TRUE(every_row(file, {}) == rows);  // not EXPECT_EQ: a failure would print them all
  EXPECT_FALSE(fs::exists(file.string() + ".packing"));
}

TEST(PackStore, AStoreAnotherConnectionHasOpenIsLeftAsItIs) {
  TempDir dir;
  const fs::path file = dir / "run.sqlite";
  run_unpacked(test_support::small_spec(), file);
  const std::vector<std::string> rows = every_row(file, {});
  PackOutcome outcome;
  {
    Store writer(file);
    Store reader(file, StoreOptions{.read_only = true, .create = false});
    reader.count("SELECT count(*) FROM collision_rows");
    outcome = pack_run_store(writer);
  }
  EXPECT_FALSE(outcome.packed.has_value());
  EXPECT_EQ(outcome.skipped, "another connection has it open");
  EXPECT_FALSE(fs::exists(file.string() + ".packing"));
  EXPECT_TRUE(every_row(file, {}) == rows);
}

TEST(PackStore, ACopyLeftByAKilledPackingIsReplaced) {
  TempDir dir;
  const fs::path file = dir / "run.sqlite";
  run_unpacked(test_support::small_spec(), file);
  const std::vector<std::string> rows = every_row(file, {});
  std::ofstream(file.string() + ".packing") << "half a copy";
  PackOutcome outcome;
  {
    Store store(file);
    outcome = pack_run_store(store);
  }
  ASSERT_TRUE(outcome.packed.has_value()) << outcome.skipped;
  EXPECT_FALSE(fs::exists(file.string() + ".packing"));
  EXPECT_TRUE(every_row(file, {}) == rows);
}

}  // namespace
}  // namespace spinshear::schema
