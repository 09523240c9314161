// The store as a file: creation, identification, versions, migrations, and files that are not
// ours, which must be refused with a clear message and left exactly as they were.
#include "spinshear/schema/store.hpp"

#include <grp.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <set>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/record_queue.hpp"
#include "spinshear/schema/run_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::dump;
using test_support::scalar;
using test_support::TempDir;

std::string message_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const StoreError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a StoreError";
  return "";
}

TEST(Store, CreatesAVersionedWalStoreWithEveryTableAndView) {
  TempDir dir;
  const auto file = dir / "new.sqlite";
  {
    Store store(file);
    EXPECT_EQ(store.schema_version(), current_schema_version());
  }
  EXPECT_EQ(scalar(file, "PRAGMA user_version"), std::to_string(current_schema_version()));
  EXPECT_EQ(scalar(file, "PRAGMA application_id"), std::to_string(kApplicationId));
  // Closed cleanly, the store leaves WAL mode: it then reads from a read-only folder.
  EXPECT_EQ(scalar(file, "PRAGMA journal_mode"), "delete");
  EXPECT_FALSE(std::filesystem::exists(file.string() + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(file.string() + "-shm"));
  std::set<std::string> objects;
  for (const auto& row : dump(file, "SELECT type || ' ' || name FROM sqlite_schema"))
    objects.insert(row);
  for (const char* table :
       {"runs", "summaries", "run_results", "sample_rows", "collision_rows",
        "collision_rows_double", "collision_ranges", "roughness_by_angle", "roughness_by_run",
        "collision_sums", "collision_angle_sums", "collision_block_sums",
        "collision_block_interference", "collision_roughness_cells", "pair_distribution",
        "profiles", "checkpoints"})
    EXPECT_TRUE(objects.contains(std::string("table ") + table)) << table;
  for (const char* view :
       {"samples", "collisions", "collisions_derived", "summaries_bagnold", "runs_bagnold"})
    EXPECT_TRUE(objects.contains(std::string("view ") + view)) << view;
  EXPECT_FALSE(objects.contains("index collisions_by_run")) << "built by merge_store";
  EXPECT_FALSE(objects.contains("index collisions_by_theta")) << "built by merge_store";
}

TEST(Store, RunFilesHaveNoCollisionIndexCampaignsHaveOne) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  ExecuteOptions stop;
  stop.stop_requested = [] { return true; };
  const RunSpec spec = test_support::small_spec(0.2);
  const std::string indexes =
      "SELECT count(*) FROM sqlite_schema WHERE name IN ('collisions_by_run', "
      "'collisions_by_theta')";
  execute_run(spec, file, stop);
  EXPECT_EQ(scalar(file, indexes), "0");
  execute_run(spec, file);
  EXPECT_EQ(scalar(file, indexes), "0") << "the engine's file stays write-optimised";
  const auto campaign_file = dir / "campaign.sqlite";
  {
    Store campaign(campaign_file);
    merge_store(campaign, file);
  }
  EXPECT_EQ(scalar(campaign_file, indexes), "1") << "collisions_by_run; nothing reads one by theta";
  EXPECT_EQ(scalar(campaign_file,
                   "SELECT name FROM sqlite_schema WHERE type = 'index' AND "
                   "tbl_name LIKE 'collision%'"),
            "collisions_by_run");
}

TEST(Store, ReopeningAStoreChangesNothing) {
  TempDir dir;
  const auto file = dir / "store.sqlite";
  { Store store(file); }
  const auto before = dump(file, "SELECT sql FROM sqlite_schema ORDER BY name");
  {
    Store store(file);
    EXPECT_EQ(store.schema_version(), current_schema_version());
  }
  EXPECT_EQ(dump(file, "SELECT sql FROM sqlite_schema ORDER BY name"), before);
}

TEST(Store, EmbeddedMigrationsAreTheSqlFilesInOrder) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(SPINSHEAR_SQL_DIR))
    if (entry.path().extension() == ".sql" && std::isdigit(entry.path().filename().string()[0]))
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(migrations().size(), files.size());
  for (std::size_t k = 0; k < files.size(); ++k) {
    EXPECT_EQ(migrations()[k].version, static_cast<int>(k) + 1);
    EXPECT_EQ(migrations()[k].name, files[k].filename().string());
    EXPECT_EQ(std::string(migrations()[k].sql), test_support::read_text(files[k])) << files[k];
  }
  EXPECT_EQ(current_schema_version(), static_cast<int>(files.size()));
  EXPECT_EQ(
      std::string(campaign_indexes_sql()),
      test_support::read_text(std::filesystem::path(SPINSHEAR_SQL_DIR) / "campaign_indexes.sql"));
}

TEST(Store, SamplesHaveOneColumnPerEngineObservableInOrder) {
  TempDir dir;
  const auto file = dir / "store.sqlite";
  { Store store(file); }
  const auto columns = dump(file, "SELECT name FROM pragma_table_info('samples') ORDER BY cid");
  ASSERT_EQ(columns.size(), 5 + engine::kObservableCount);
  EXPECT_EQ(columns[0], "run");
  EXPECT_EQ(columns[1], "step");
  for (std::size_t k = 0; k < engine::kObservableCount; ++k)
    EXPECT_EQ(columns[5 + k], engine::name(static_cast<engine::Observable>(k)));
}

TEST(Store, MathFunctionsOfTheCookbookAreAvailable) {
  // docs/schema.md uses sqrt() and atan(): SQLite's optional math functions (Debian enables
  // them). The store itself never needs them: theta is computed at insert.
  TempDir dir;
  const auto file = dir / "store.sqlite";
  { Store store(file); }
  EXPECT_EQ(scalar(file, "SELECT sqrt(4.0), atan(1.0) * 4 = pi()"), "0x1p+1|1");
}

TEST(Store, RefusesAFileThatIsNotSQLiteAndLeavesItUntouched) {
  TempDir dir;
  const auto file = dir / "notes.sqlite";
  const std::string text = "These are my notes, not a database.\n";
  test_support::write_text(file, text);
  const std::string message = message_of([&] { Store store(file); });
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("not an SQLite database"), std::string::npos) << message;
  EXPECT_EQ(test_support::read_text(file), text);
  EXPECT_FALSE(std::filesystem::exists(file.string() + "-wal"));
}

TEST(Store, RefusesAnotherApplicationsDatabaseAndLeavesItUntouched) {
  TempDir dir;
  const auto file = dir / "other.sqlite";
  test_support::raw_execute(file,
                            "CREATE TABLE accounts (name TEXT); INSERT INTO accounts VALUES ('x')");
  const std::string message = message_of([&] { Store store(file); });
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("not a spinshear store"), std::string::npos) << message;
  EXPECT_EQ(scalar(file, "SELECT name FROM accounts"), "x");
  EXPECT_EQ(scalar(file, "PRAGMA journal_mode"), "delete");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM sqlite_schema"), "1");
}

TEST(Store, RefusesAStoreOfANewerVersionAndLeavesItIntact) {
  TempDir dir;
  const auto file = dir / "future.sqlite";
  RunSpec spec = test_support::small_spec(0.2);
  execute_run(spec, file);
  const auto before = test_support::results_of(file);
  const int future = current_schema_version() + 1;
  test_support::raw_execute(file, "PRAGMA user_version = " + std::to_string(future));
  const std::string message = message_of([&] { Store store(file); });
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("newer spinshear"), std::string::npos) << message;
  EXPECT_NE(message.find("version " + std::to_string(future)), std::string::npos) << message;
  EXPECT_EQ(scalar(file, "PRAGMA user_version"), std::to_string(future));
  EXPECT_EQ(test_support::results_of(file), before);
  // execute_run reports the same, and still changes nothing.
  EXPECT_THROW(execute_run(spec, file), StoreError);
  EXPECT_EQ(test_support::results_of(file), before);
}

TEST(Store, RefusesAFolderAndAMissingFolderByName) {
  TempDir dir;
  std::string message = message_of([&] { Store store(dir.path()); });
  EXPECT_NE(message.find("is a folder"), std::string::npos) << message;
  const auto nowhere = dir / "missing" / "run.sqlite";
  message = message_of([&] { Store store(nowhere); });
  EXPECT_NE(message.find(nowhere.string()), std::string::npos) << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(nowhere));
}

TEST(Store, ReadOnlyOpeningNeitherCreatesNorWrites) {
  TempDir dir;
  const auto file = dir / "absent.sqlite";
  StoreOptions read_only;
  read_only.read_only = true;
  EXPECT_THROW(Store(file, read_only), StoreError);
  EXPECT_FALSE(std::filesystem::exists(file));
  { Store store(file); }
  Store store(file, read_only);
  EXPECT_EQ(store.schema_version(), current_schema_version());
  EXPECT_THROW(store.execute("DELETE FROM runs"), StoreError);
}

// The migration mechanism, with a schema history of its own.
const Migration kBrokenFirst{1, "0001_broken.sql",
                             "CREATE TABLE notes (x); SELECT * FROM nowhere;"};
const Migration kV1{1, "0001_first.sql", "CREATE TABLE notes (text TEXT NOT NULL);"};
const Migration kBroken{2, "0002_broken.sql",
                        "ALTER TABLE notes ADD COLUMN author TEXT; SELECT * FROM no_such_table;"};
const Migration kV2{2, "0002_second.sql",
                    "ALTER TABLE notes ADD COLUMN author TEXT; UPDATE notes SET author = 'old';"};

// A child process that opens `file` for writing, says so through a pipe and waits to be killed.
class WriterProcess {
 public:
  explicit WriterProcess(const std::filesystem::path& file) {
    int ready[2];
    if (pipe(ready) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      close(ready[0]);
      try {
        Store store(file);
        store.execute("CREATE TABLE note (x); INSERT INTO note VALUES (1)");
        [[maybe_unused]] const auto n = write(ready[1], "y", 1);
        pause();
      } catch (...) {
        _exit(3);
      }
      _exit(0);
    }
    close(ready[1]);
    char byte = 0;
    const auto n = read(ready[0], &byte, 1);
    close(ready[0]);
    if (n != 1) throw std::runtime_error("the writer process could not open the store");
  }
  ~WriterProcess() { stop(); }
  pid_t pid() const { return pid_; }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

TEST(StoreLock, AWriterKeepsOtherProcessesWritersOutAndIsNamedByItsPid) {
  TempDir dir;
  const auto file = dir / "busy.sqlite";
  WriterProcess writer(file);
  const std::string holder = "process " + std::to_string(writer.pid());
  EXPECT_EQ(store_writer(file), holder);
  try {
    Store second(file);
    ADD_FAILURE() << "a second writer must be refused";
  } catch (const StoreLockedError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("is being written by " + holder), std::string::npos) << message;
  }
  {
    // Readers are not kept out: they see what the writer committed.
    Store reader(file, {.read_only = true});
    EXPECT_EQ(reader.count("SELECT 1 FROM note"), 1);
  }
  writer.stop();  // a killed writer's lock dies with it
  EXPECT_EQ(store_writer(file), std::nullopt);
  Store after(file);
  EXPECT_EQ(after.count("SELECT 1 FROM note"), 1);
}

TEST(StoreLock, WritersOfOneProcessShareTheLock) {
  TempDir dir;
  const auto file = dir / "shared.sqlite";
  Store first(file);
  {
    Store second(file);
    second.execute("CREATE TABLE note (x)");
  }
  first.execute("INSERT INTO note VALUES (1)");  // still open, still locked for this process
  EXPECT_EQ(store_writer(file), std::nullopt) << "this process's own lock is no other writer";
}

TEST(StoreLock, ACompleteRunIsNeverMarkedFailed) {
  // The two simulate on one store, in one process: a writer that took the run up while
  // it was running fails after another session completed it.
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = test_support::small_spec(0.2);
  Store store(file);
  RunWriter late(store, run_row(spec));
  ASSERT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);
  late.mark_failed("UNIQUE constraint failed: samples.run, samples.step");
  EXPECT_EQ(scalar(file, "SELECT status || '|' || coalesce(error, '') FROM runs"), "complete|");
}

// A complete collision of pair (k mod 400, k mod 400 + 1) for the record queue's tests.
engine::CollisionRecord queued_collision(std::uint32_t k, std::uint64_t first_step) {
  engine::CollisionRecord r;
  r.i = k % 400;
  r.j = r.i + 1;
  r.first_step = first_step;
  r.last_step = first_step + 10;
  r.pre = {1.0, 0.0, 1.0, 0.5};
  r.post = {0.0, 1.0, -1.0, -0.2};
  r.complete = true;
  return r;
}

// The record queue's thread copies the log into the store file, through its own connection,
// after a batch or a checkpoint it commits leaves as many pages there as SQLite's own copy
// waits for (here 20), so that the run's connection does not copy it at its next commit; a
// smaller log waits for the close, or for a checkpoint that the caller waits for. Seen in the
// store file alone (a copy without its -wal): it holds the first checkpoint's 2000 rows and
// not the second's 10, then the third's too, which the caller waited for; and once the queue
// stops, the run's connection gets SQLite's copy back.
TEST(RecordQueue, ItsThreadCopiesALargeLogIntoTheStoreFileAndLeavesASmallOne) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  Store store(file);
  RunWriter writer(store, run_row(test_support::small_spec()));
  store.execute("PRAGMA wal_autocheckpoint = 20");
  auto autocheckpoint = [&] {
    Statement pages = store.prepare("PRAGMA wal_autocheckpoint");
    return pages.step() ? pages.column_int(0) : -1;
  };
  auto add = [](RecordQueue& queue, std::uint32_t first, std::uint32_t count) {
    for (std::uint32_t k = first; k < first + count; ++k)
      queue.on_collision(queued_collision(k, 10 + k));
  };
  // The store file as another process would find it without the log.
  auto alone = [&, copies = 0]() mutable {
    const auto copy = dir / ("alone" + std::to_string(++copies) + ".sqlite");
    std::filesystem::copy_file(file, copy);
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(copy.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, "PRAGMA journal_mode = DELETE", nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
    return scalar(copy, "SELECT count(*) || ' ' || (SELECT step FROM checkpoints) FROM collisions");
  };
  {
    RecordQueue queue(writer, 64);
    EXPECT_EQ(autocheckpoint(), 0) << "the run's connection still copies the log itself";
    add(queue, 0, 2000);
    queue.checkpoint({1, 2, 3}, {2200, 1.0, 1});
    add(queue, 2000, 10);
    queue.checkpoint({1, 2, 3}, {2300, 1.0, 1});
    queue.drain();
    EXPECT_EQ(alone(), "2000 2200");
    add(queue, 2010, 5);
    queue.checkpoint({1, 2, 3}, {2400, 1.0, 1}, RunStatus::running, true);
    queue.stop();  // after the copy
    EXPECT_EQ(alone(), "2015 2400");
  }
  EXPECT_EQ(autocheckpoint(), 20);
  ASSERT_TRUE(std::filesystem::exists(dir / "run.sqlite-wal")) << "the store is still open";
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM collisions"), "2015");
}

// The record queue commits each batch as it comes (another connection sees it before the next
// checkpoint), and a failure's abandon() deletes the batches and samples after the last
// checkpoint, so that the store is at that checkpoint again; the run's next records take the
// collision ids after it, as in a rerun that resumes from it.
TEST(RecordQueue, CommitsEachBatchAndAFailureLeavesTheStoreAtItsLastCheckpoint) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  Store store(file);
  RunWriter writer(store, run_row(test_support::small_spec()));
  std::uint64_t next_step = 10;
  auto add = [&](RecordQueue& queue, std::uint32_t collisions, std::uint32_t samples) {
    for (std::uint32_t k = 1; k <= samples; ++k) {
      engine::Sample sample;
      sample.step = next_step + k;
      queue.add(sample);
    }
    for (std::uint32_t k = 1; k <= collisions; ++k)
      queue.on_collision(queued_collision(k, next_step + k));
    next_step += std::max(collisions, samples) + 20;
  };
  {
    RecordQueue queue(writer, 64);
    add(queue, 100, 5);
    queue.checkpoint({1, 2, 3}, {next_step, 1.0, 1}, RunStatus::running, true);
    add(queue, 200, 7);
    queue.drain();  // 192 of the 207 records in three batches; 15 collisions wait for more
    EXPECT_EQ(scalar(file, "SELECT count(*) FROM collisions"), "285");
    EXPECT_EQ(scalar(file, "SELECT count(*) FROM samples"), "12");
    queue.stop();
  }
  writer.abandon();
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM collisions"), "100");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM samples"), "5");
  {
    RecordQueue queue(writer, 64);
    add(queue, 30, 2);
    queue.checkpoint({4, 5, 6}, {next_step, 2.0, 2}, RunStatus::running, true);
  }
  EXPECT_EQ(scalar(file,
                   "SELECT count(*) || ' ' || min(collision_id) || ' ' || "
                   "max(collision_id) FROM collisions"),
            "130 1 130");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM samples"), "7");
  EXPECT_EQ(scalar(file, "SELECT last_collision_id FROM checkpoints"), "130");
}

TEST(Store, RefusesADeviceAsNotARegularFile) {
  const std::string message = message_of([] { Store store("/dev/null"); });
  EXPECT_NE(message.find("/dev/null: is not a regular file"), std::string::npos) << message;
  EXPECT_EQ(message.find("full"), std::string::npos) << message;
}

TEST(Store, ARefusedNewStoreLeavesNoFileBehind) {
  TempDir dir;
  const auto file = dir / "new.sqlite";
  const std::string message = message_of([&] { Store store(file, {}, {kBrokenFirst}); });
  EXPECT_NE(message.find("nothing was changed"), std::string::npos) << message;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    EXPECT_FALSE(std::filesystem::exists(file.string() + suffix)) << suffix;
}

TEST(Store, ARunStoreCreatedForARefusedRunIsRemovedAtClose) {
  TempDir dir;
  const auto fresh = dir / "fresh.sqlite";
  { Store store(fresh, options_for_run_store(fresh, {})); }  // created, nothing written
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    EXPECT_FALSE(std::filesystem::exists(fresh.string() + suffix)) << suffix;
  const auto kept = dir / "kept.sqlite";
  { Store store(kept); }  // an empty store opened without the option stays
  { Store store(kept, options_for_run_store(kept, {})); }  // existed before: stays
  EXPECT_TRUE(std::filesystem::exists(kept));
  const auto written = dir / "written.sqlite";
  {
    Store store(written, options_for_run_store(written, {}));
    store.execute("CREATE TABLE note (x); INSERT INTO note VALUES (1)");
  }
  EXPECT_EQ(scalar(written, "SELECT x FROM note"), "1");
}

TEST(Store, ACompleteStoreReadsFromAFolderNoOneMayWrite) {
  TempDir dir;
  const auto folder = dir / "archive";
  std::filesystem::create_directory(folder);
  const auto file = folder / "run.sqlite";
  ASSERT_EQ(execute_run(test_support::small_spec(0.2), file).outcome, RunOutcome::completed);
  std::filesystem::permissions(folder, std::filesystem::perms::owner_write,
                               std::filesystem::perm_options::remove);
  // Even a WAL store left without its -wal file reads as immutable there.
  for (const bool wal : {false, true}) {
    SCOPED_TRACE(wal ? "WAL header" : "rollback journal");
    if (wal) {
      std::filesystem::permissions(folder, std::filesystem::perms::owner_write,
                                   std::filesystem::perm_options::add);
      test_support::raw_execute(file, "PRAGMA journal_mode = WAL");
      std::filesystem::permissions(folder, std::filesystem::perms::owner_write,
                                   std::filesystem::perm_options::remove);
    }
    if (geteuid() == 0) {
      // Root writes anywhere: read as nobody in a child process.
      const pid_t child = fork();
      if (child == 0) {
        if (setgroups(0, nullptr) != 0 || setgid(65534) != 0 || setuid(65534) != 0) _exit(120);
        try {
          Store store(file, {.read_only = true, .create = false});
          _exit(store.count("SELECT 1 FROM runs WHERE status = 'complete'") == 1 ? 0 : 4);
        } catch (...) {
          _exit(5);
        }
      }
      int status = 0;
      waitpid(child, &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    } else {
      Store store(file, {.read_only = true, .create = false});
      EXPECT_EQ(store.count("SELECT 1 FROM runs WHERE status = 'complete'"), 1);
    }
  }
  std::filesystem::permissions(folder, std::filesystem::perms::owner_write,
                               std::filesystem::perm_options::add);
}

TEST(Migrations, UpgradeAnOlderStoreAndKeepItsData) {
  TempDir dir;
  const auto file = dir / "old.sqlite";
  {
    Store store(file, {}, {kV1});
    EXPECT_EQ(store.schema_version(), 1);
    store.execute("INSERT INTO notes VALUES ('written last year')");
  }
  {
    Store store(file, {}, {kV1, kV2});
    EXPECT_EQ(store.schema_version(), 2);
  }
  EXPECT_EQ(scalar(file, "PRAGMA user_version"), "2");
  EXPECT_EQ(scalar(file, "SELECT text, author FROM notes"), "written last year|old");
}

TEST(Migrations, AFailingMigrationChangesNothing) {
  TempDir dir;
  const auto file = dir / "old.sqlite";
  {
    Store store(file, {}, {kV1});
    store.execute("INSERT INTO notes VALUES ('keep me')");
  }
  const std::string message = message_of([&] { Store store(file, {}, {kV1, kBroken}); });
  EXPECT_NE(message.find("0002_broken.sql"), std::string::npos) << message;
  EXPECT_NE(message.find("nothing was changed"), std::string::npos) << message;
  EXPECT_EQ(scalar(file, "PRAGMA user_version"), "1");
  EXPECT_EQ(dump(file, "SELECT name FROM pragma_table_info('notes')"),
            std::vector<std::string>{"text"});
  EXPECT_EQ(scalar(file, "SELECT text FROM notes"), "keep me");
}

TEST(Migrations, MustBeNumberedWithoutGaps) {
  TempDir dir;
  const Migration v3{3, "0003_third.sql", "SELECT 1;"};
  EXPECT_THROW(Store(dir / "x.sqlite", {}, {kV1, v3}), std::logic_error);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.sqlite"));
}

TEST(Store, ASizeLimitFailsLikeAFullDiskAndKeepsWhatWasCommitted) {
  TempDir dir;
  const auto file = dir / "small.sqlite";
  const auto reference_file = dir / "reference.sqlite";
  RunSpec spec = test_support::small_spec(1.0);
  execute_run(spec, reference_file);

  // First session: stopped after its first checkpoint.
  ExecuteOptions first;
  first.checkpoint_every_steps = 400;
  int polls = 0;
  first.stop_requested = [&polls] { return ++polls > 300; };
  ASSERT_EQ(execute_run(spec, file, first).outcome, RunOutcome::interrupted);
  const auto collisions_before = dump(file, "SELECT * FROM collisions ORDER BY collision_id");
  const auto samples_before = dump(file, "SELECT * FROM samples ORDER BY step");
  ASSERT_FALSE(collisions_before.empty());

  // Second session: the file may not grow.
  ExecuteOptions limited;
  limited.checkpoint_every_steps = 400;
  limited.store.max_page_count = std::stoull(scalar(file, "PRAGMA page_count"));
  const std::string message = message_of([&] { execute_run(spec, file, limited); });
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("full"), std::string::npos) << message;
  // What was committed is still there and readable; the run is marked failed.
  const auto collisions_after = dump(file, "SELECT * FROM collisions ORDER BY collision_id");
  ASSERT_GE(collisions_after.size(), collisions_before.size());
  EXPECT_TRUE(
      std::equal(collisions_before.begin(), collisions_before.end(), collisions_after.begin()));
  const auto samples_after = dump(file, "SELECT * FROM samples ORDER BY step");
  EXPECT_TRUE(std::equal(samples_before.begin(), samples_before.end(), samples_after.begin()));
  EXPECT_EQ(scalar(file, "SELECT status FROM runs"), "failed");
  EXPECT_NE(scalar(file, "SELECT error FROM runs").find("full"), std::string::npos);

  // With space again, the same call finishes the run as if nothing had happened.
  EXPECT_EQ(execute_run(spec, file).outcome, RunOutcome::completed);
  EXPECT_EQ(test_support::results_of(file), test_support::results_of(reference_file));
}

}  // namespace
}  // namespace spinshear::schema

namespace spinshear::schema {
namespace {

// The cpu_seconds migration: found by its name, so the test does not depend on which other
// migrations exist or on its number.
TEST(Migrations, CpuSecondsIsAddedToOldStoresAndWrittenByEveryRun) {
  TempDir dir;
  std::vector<Migration> before;
  for (const Migration& m : migrations()) {
    if (m.name.find("run_cpu_seconds") != std::string::npos) break;
    before.push_back(m);
  }
  ASSERT_LT(before.size(), migrations().size()) << "no *_run_cpu_seconds.sql migration";
  const auto file = dir / "old.sqlite";
  { Store old(file, {}, before); }
  const std::string has_column =
      "SELECT count(*) FROM pragma_table_info('runs') WHERE name = 'cpu_seconds'";
  EXPECT_EQ(scalar(file, has_column), "0");
  { Store migrated(file); }
  EXPECT_EQ(scalar(file, has_column), "1");

  // A run stores its CPU time: positive, and not more than its threads could spend in its
  // wall clock (plus the clocks' resolution).
  const auto run = dir / "run.sqlite";
  const runner::RunResult result = runner::execute_run(test_support::small_spec(1.0), run);
  EXPECT_GT(result.cpu_seconds, 0.0);
  EXPECT_EQ(scalar(run, "SELECT cpu_seconds > 0 FROM runs"), "1");
  EXPECT_EQ(scalar(run, "SELECT cpu_seconds <= 2 * wall_seconds + 0.05 FROM runs"), "1");
  // A run stored before the column existed reads as 0.
  test_support::raw_execute(run, "UPDATE runs SET cpu_seconds = NULL");
  Store store(run);
  ASSERT_EQ(stored_runs(store).size(), 1u);
  EXPECT_EQ(stored_runs(store).front().cpu_seconds, 0.0);
}

// The compact collision rows (0008): a store written before keeps its collisions bit for bit.
// A run of today in double precision gives the rows; they are copied into a store of the
// versions before 0008 (its `collisions` table and the columns its `runs` had then), which the
// store then migrates: the view `collisions` shows every row with the same values, the run is
// marked double, and the per-run aggregates 0008 builds from the old rows count them all.
TEST(Migrations, CompactCollisionsKeepEveryRowOfAnOlderStoreBitForBit) {
  TempDir dir;
  RunSpec spec = test_support::small_spec(2.0);
  spec.record.collisions_in_double = true;
  const auto today = dir / "today.sqlite";
  runner::execute_run(spec, today);
  std::vector<Migration> before;
  for (const Migration& m : migrations()) {
    if (m.name.find("compact_collisions") != std::string::npos) break;
    before.push_back(m);
  }
  ASSERT_LT(before.size(), migrations().size()) << "no *_compact_collisions.sql migration";
  const auto old = dir / "old.sqlite";
  { Store created(old, {}, before); }
  auto columns = [&](const std::string& table) {
    std::string list;
    for (const std::string& name :
         test_support::dump(old, "SELECT name FROM pragma_table_info('" + table + "')"))
      list += (list.empty() ? "\"" : ", \"") + name + "\"";
    return list;
  };
  const std::string run_columns = columns("runs"), collision_columns = columns("collisions");
  test_support::raw_execute(old, "ATTACH '" + today.string() + "' AS today; " +
                                     "INSERT INTO runs (" + run_columns + ") SELECT " +
                                     run_columns + " FROM today.runs; " +
                                     "INSERT INTO collisions (" + collision_columns + ") SELECT " +
                                     collision_columns + " FROM today.collision_rows_double;");
  const std::string count = "SELECT count(*) FROM collisions";
  ASSERT_GT(std::stoll(scalar(old, count)), 1000) << "the run recorded too few collisions";
  { Store migrated(old); }
  EXPECT_EQ(scalar(old, "SELECT collision_precision FROM runs"), "double");
  const std::string rows =
      "SELECT collision_id, i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t, "
      "post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete, theta "
      "FROM collisions ORDER BY collision_id";
  // As text with every digit a double holds (dump writes REALs with %.17g).
  EXPECT_EQ(test_support::dump(old, rows), test_support::dump(today, rows));
  EXPECT_EQ(scalar(old, "SELECT collisions FROM collision_ranges"), scalar(old, count));
  EXPECT_EQ(scalar(old, "SELECT sum(beta_samples) FROM roughness_by_angle"),
            scalar(old,
                   "SELECT count(*) FROM collisions WHERE theta IS NOT NULL AND complete = 1 "
                   "AND pre_xi_t <> 0"));
  // 0008's SQL bins the old rows as the run writer bins today's.
  const std::string bins = "SELECT bin, beta_samples FROM roughness_by_angle ORDER BY bin";
  EXPECT_EQ(test_support::dump(old, bins), test_support::dump(today, bins));
}

}  // namespace
}  // namespace spinshear::schema
