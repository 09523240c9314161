// Compacting a completed run store (schema/compact_store.hpp): the same rows, every value the same
// bits, in fewer pages, when a twentieth of its pages are free; a store whose pages are full (a
// run's, since schema version 12), that is not the run's alone, or that another connection has
// open, is left exactly as it was.
#include "spinshear/schema/compact_store.hpp"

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

RunResult run_uncompacted(const RunSpec& spec, const fs::path& file) {
  ExecuteOptions options;
  options.compact_store = false;
  return execute_run(spec, file, options);
}

// Free pages as large as the file was, and no row changed: a table filled and dropped.
void free_pages(const fs::path& file) {
  test_support::raw_execute(file, "CREATE TABLE scratch AS SELECT randomblob(" +
                                      std::to_string(fs::file_size(file)) +
                                      ") AS b; DROP TABLE scratch;");
}

// The unused bytes of the collision rows' leaves, per mille, the last leaf (filled as far as the
// rows reached) aside: about 0 when appending fills them, about 100 for the WITHOUT ROWID table
// of versions 8 to 11, which split them evenly.
const char* const kUnusedPerMille =
    "SELECT CAST(1000 * sum(unused) / sum(pgsize) AS INTEGER) FROM dbstat WHERE name = "
    "'collision_rows' AND pagetype = 'leaf' AND pageno <> (SELECT max(pageno) FROM dbstat WHERE "
    "name = 'collision_rows' AND pagetype = 'leaf')";

TEST(CompactStore, ACompactedStoreHoldsTheSameRowsInFewerPages) {
  TempDir dir;
  const fs::path loose = dir / "loose.sqlite", compacted = dir / "compacted.sqlite";
  const RunSpec spec = test_support::small_spec(3.0);
  ASSERT_FALSE(run_uncompacted(spec, loose).compacted.has_value());
  // The collision rows fill their pages as they are appended: nothing of them to gain.
  EXPECT_LT(std::stoi(scalar(loose, kUnusedPerMille)), 10);
  free_pages(loose);
  fs::copy_file(loose, compacted);
  CompactOutcome outcome;
  {
    Store store(compacted);
    outcome = compact_run_store(store);
  }
  ASSERT_TRUE(outcome.compacted.has_value()) << outcome.skipped;
  EXPECT_EQ(outcome.compacted->bytes_before, fs::file_size(loose));
  EXPECT_EQ(outcome.compacted->bytes_after, fs::file_size(compacted));
  EXPECT_LT(2 * fs::file_size(compacted), fs::file_size(loose) + 4096 * 16);
  EXPECT_FALSE(fs::exists(compacted.string() + ".compacting"));

  // Clock columns included; EXPECT_TRUE, since a failure would print every row.
  EXPECT_TRUE(every_row(compacted, {}) == every_row(loose, {}));
  for (const char* pragma : {"user_version", "application_id", "page_size"})
    EXPECT_EQ(scalar(compacted, std::string("PRAGMA ") + pragma),
              scalar(loose, std::string("PRAGMA ") + pragma))
        << pragma;
  EXPECT_EQ(scalar(compacted, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar(compacted, "PRAGMA freelist_count"), "0");
}

TEST(CompactStore, ACompletedRunWhosePagesAreFullLeavesItsStoreAsItIs) {
  TempDir dir;
  const RunSpec spec = test_support::small_spec();
  const RunResult loose = run_uncompacted(spec, dir / "a.sqlite");
  std::vector<std::string> notices;
  ExecuteOptions options;
  options.on_notice = [&notices](const std::string& text) { notices.push_back(text); };
  const RunResult run = execute_run(spec, dir / "b.sqlite", options);
  EXPECT_FALSE(run.compacted.has_value());
  EXPECT_TRUE(notices.empty()) << notices.front();
  EXPECT_TRUE(every_row(dir / "b.sqlite", test_support::kClockColumns) ==
              every_row(dir / "a.sqlite", test_support::kClockColumns));
  EXPECT_EQ(run.collisions, loose.collisions);
  EXPECT_LT(20 * std::stoll(scalar(dir / "b.sqlite", "PRAGMA freelist_count")),
            std::stoll(scalar(dir / "b.sqlite", "PRAGMA page_count")));

  // Run again, it is read back as it is; grown, it equals the longer run made in one go.
  EXPECT_EQ(execute_run(spec, dir / "b.sqlite").outcome, RunOutcome::already_complete);
  const RunSpec longer = test_support::small_spec(1.5);
  ASSERT_EQ(execute_run(longer, dir / "b.sqlite").outcome, RunOutcome::completed);
  ASSERT_EQ(execute_run(longer, dir / "c.sqlite").outcome, RunOutcome::completed);
  const std::string rows = "SELECT * FROM collisions ORDER BY collision_id";
  EXPECT_TRUE(test_support::dump(dir / "b.sqlite", rows) ==
              test_support::dump(dir / "c.sqlite", rows));
}

// A store of the layout before version 12, migrated: the same collisions and samples to the bit
// in the views, and compacted to the size of a store written today.
TEST(CompactStore, AStoreMigratedFromTheOlderLayoutShowsTheSameRowsAndIsCompacted) {
  TempDir dir;
  const fs::path today = dir / "today.sqlite", older = dir / "older.sqlite";
  const RunSpec spec = test_support::small_spec(3.0);
  run_uncompacted(spec, today);
  fs::copy_file(today, older);
  {
    Store store(older);
    test_support::write_version_11_layout(store);
    store.execute("PRAGMA user_version = 11");
  }
  ASSERT_EQ(scalar(older,
                   "SELECT count(*) FROM pragma_table_info('collision_rows') WHERE name = "
                   "'pre_phi'"),
            "1");
  CompactOutcome outcome;
  {
    Store store(older);  // migrated to versions 12 and 13
    outcome = compact_run_store(store);
  }
  ASSERT_TRUE(outcome.compacted.has_value()) << outcome.skipped;
  EXPECT_EQ(scalar(older, "PRAGMA user_version"), scalar(today, "PRAGMA user_version"));
  const std::string rows = "SELECT * FROM collisions ORDER BY collision_id";
  EXPECT_TRUE(test_support::dump(older, rows) == test_support::dump(today, rows));
  EXPECT_TRUE(test_support::dump(older, "SELECT * FROM collision_rows") ==
              test_support::dump(today, "SELECT * FROM collision_rows"));
  // The samples, through version 13's derived columns: the same stored and shown values.
  EXPECT_TRUE(test_support::dump(older, "SELECT * FROM sample_rows") ==
              test_support::dump(today, "SELECT * FROM sample_rows"));
  EXPECT_TRUE(test_support::dump(older, "SELECT * FROM samples ORDER BY step") ==
              test_support::dump(today, "SELECT * FROM samples ORDER BY step"));
  EXPECT_LE(fs::file_size(older), fs::file_size(today) + 4096 * 8);
  EXPECT_LT(std::stoi(scalar(older, kUnusedPerMille)), 10);
}

TEST(CompactStore, AStoreOfTwoRunsIsLeftAsItIs) {
  TempDir dir;
  const fs::path file = dir / "shared.sqlite";
  run_uncompacted(test_support::small_spec(), file);
  // A run store holds one run (execute_run refuses another), so the second is put in by plain
  // SQL, as a user sharing one file among runs might have.
  test_support::raw_execute(file,
                            "CREATE TEMP TABLE copied AS SELECT * FROM runs; UPDATE copied SET "
                            "run = run + 1, run_id = 'other', canonical = canonical || ' other'; "
                            "INSERT INTO runs SELECT * FROM copied");
  const std::vector<std::string> rows = every_row(file, {});
  const auto size = fs::file_size(file);
  CompactOutcome outcome;
  {
    Store store(file);
    outcome = compact_run_store(store);
  }
  EXPECT_FALSE(outcome.compacted.has_value());
  EXPECT_EQ(outcome.skipped, "it holds 2 runs");
  EXPECT_EQ(fs::file_size(file), size);
  EXPECT_TRUE(every_row(file, {}) == rows);  // not EXPECT_EQ: a failure would print them all
  EXPECT_FALSE(fs::exists(file.string() + ".compacting"));
}

TEST(CompactStore, AStoreAnotherConnectionHasOpenIsLeftAsItIs) {
  TempDir dir;
  const fs::path file = dir / "run.sqlite";
  run_uncompacted(test_support::small_spec(), file);
  free_pages(file);
  const std::vector<std::string> rows = every_row(file, {});
  CompactOutcome outcome;
  {
    Store writer(file);
    Store reader(file, StoreOptions{.read_only = true, .create = false});
    reader.count("SELECT count(*) FROM collision_rows");
    outcome = compact_run_store(writer);
  }
  EXPECT_FALSE(outcome.compacted.has_value());
  EXPECT_EQ(outcome.skipped, "another connection has it open");
  EXPECT_FALSE(fs::exists(file.string() + ".compacting"));
  EXPECT_TRUE(every_row(file, {}) == rows);
}

TEST(CompactStore, ACopyLeftByAKilledPackingIsReplaced) {
  TempDir dir;
  const fs::path file = dir / "run.sqlite";
  run_uncompacted(test_support::small_spec(), file);
  free_pages(file);
  const std::vector<std::string> rows = every_row(file, {});
  std::ofstream(file.string() + ".compacting") << "half a copy";
  CompactOutcome outcome;
  {
    Store store(file);
    outcome = compact_run_store(store);
  }
  ASSERT_TRUE(outcome.compacted.has_value()) << outcome.skipped;
  EXPECT_FALSE(fs::exists(file.string() + ".compacting"));
  EXPECT_TRUE(every_row(file, {}) == rows);
}

}  // namespace
}  // namespace spinshear::schema
