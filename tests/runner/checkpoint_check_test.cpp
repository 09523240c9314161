// Checkpoints that prove they are intact (issue 24, item 4): a run resumes only from a checkpoint
// whose engine state has the CRC-32C the store wrote with it, which the engine accepts and which
// stands at the step its row in `checkpoints` names, inside the run's window. A damaged one is
// refused with a clear error, before the run's row or any of its records changes: the store is left
// byte for byte as it was.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstring>
#include <string>
#include <vector>

#include "spinshear/schema/checksum.hpp"
#include "spinshear/schema/run_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::read_text;
using test_support::scalar;
using test_support::TempDir;

// A run stopped at its first checkpoint: the store of an interrupted run.
RunSpec interrupted_run(const std::filesystem::path& file) {
  const RunSpec spec = test_support::small_spec();
  ExecuteOptions options;
  options.checkpoint_every_steps = 200;
  options.stop_requested = [] { return true; };
  const RunResult first = execute_run(spec, file, options);
  EXPECT_EQ(first.outcome, RunOutcome::interrupted);
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM checkpoints"), "1");
  return spec;
}

std::vector<std::uint8_t> blob_of(const std::filesystem::path& file) {
  Store store(file, {.read_only = true, .create = false});
  Statement s = store.prepare("SELECT engine_state FROM checkpoints");
  EXPECT_TRUE(s.step());
  return s.column_blob(0);
}

// What a changed blob's checksum becomes: the one stored stays (a flipped bit as a disk or a
// copy makes it), or none (a store older than the checksum, whose blob only the engine checks).
enum class Checksum { kept, none };

void set_blob(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes,
              Checksum checksum) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  const char* sql = checksum == Checksum::kept
                        ? "UPDATE checkpoints SET engine_state = ?"
                        : "UPDATE checkpoints SET engine_state = ?, engine_state_crc32c = NULL";
  ASSERT_EQ(sqlite3_prepare_v2(db, sql, -1, &s, nullptr), SQLITE_OK);
  sqlite3_bind_blob(s, 1, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
  EXPECT_EQ(sqlite3_step(s), SQLITE_DONE);
  sqlite3_finalize(s);
  sqlite3_close(db);
}

// Where the checkpoint's step lies in its bytes: the first place its 8 bytes stand.
std::size_t step_offset(const std::vector<std::uint8_t>& bytes, std::uint64_t step) {
  std::uint8_t pattern[8];
  std::memcpy(pattern, &step, sizeof pattern);
  for (std::size_t at = 0; at + 8 <= bytes.size(); ++at)
    if (std::memcmp(bytes.data() + at, pattern, 8) == 0) return at;
  ADD_FAILURE() << "the step " << step << " is not in the checkpoint's bytes";
  return 0;
}

// Resuming is refused naming the damage, and the file is exactly as it was.
void expect_refused(const RunSpec& spec, const std::filesystem::path& file,
                    const std::string& why) {
  const std::string before = read_text(file);
  try {
    execute_run(spec, file);
    ADD_FAILURE() << "a damaged checkpoint was resumed from";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("the run is left as it was"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(read_text(file) == before) << "the refused resume changed the store";
  EXPECT_FALSE(std::filesystem::exists(file.string() + "-wal"));
}

TEST(CheckpointCheck, AFlippedBitInTheStepOfTheEngineStateIsRefusedAndTheRunLeftAsItWas) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = interrupted_run(file);
  const std::uint64_t step = std::stoull(scalar(file, "SELECT step FROM checkpoints"));
  std::vector<std::uint8_t> bytes = blob_of(file);
  const std::size_t at = step_offset(bytes, step);
  // The reproducer: one bit of the step, which gave a window of 1,368,576 steps, not 600,000.
  std::vector<std::uint8_t> flipped = bytes;
  flipped[at + 2] ^= 0x10;
  // The step 2^63 - 1 in the bytes (which gave a complete run with an empty summary).
  std::vector<std::uint8_t> huge = bytes;
  const std::uint64_t largest = (std::uint64_t{1} << 63) - 1;
  std::memcpy(huge.data() + at, &largest, sizeof largest);
  for (const auto* damaged : {&flipped, &huge}) {
    set_blob(file, *damaged, Checksum::kept);
    expect_refused(spec, file, "does not have the CRC-32C checksum stored with it");
  }
  // Without a checksum (an older store) the engine's state and the row's step disagree.
  for (const auto* damaged : {&flipped, &huge}) {
    set_blob(file, *damaged, Checksum::none);
    expect_refused(spec, file, "damaged");
  }
}

// A flipped bit that no field check can see (in the middle of the disks' positions) is caught
// by the checksum the store wrote with the blob.
TEST(CheckpointCheck, AFlippedBitAnywhereInTheBlobFailsItsChecksum) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = interrupted_run(file);
  std::vector<std::uint8_t> bytes = blob_of(file);
  EXPECT_EQ(scalar(file, "SELECT engine_state_crc32c FROM checkpoints"),
            std::to_string(crc32c(bytes)));
  bytes[bytes.size() / 2] ^= 0x01;
  set_blob(file, bytes, Checksum::kept);
  expect_refused(spec, file, "does not have the CRC-32C checksum stored with it");
}

TEST(CheckpointCheck, TheChecksumIsCrc32c) {
  const std::string text = "123456789";
  EXPECT_EQ(crc32c({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}), 0xE3069283u);
  EXPECT_EQ(crc32c({}), 0u);
}

TEST(CheckpointCheck, ACheckpointRowThatDisagreesWithItsEngineStateIsRefused) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = interrupted_run(file);
  test_support::raw_execute(file, "UPDATE checkpoints SET step = step + 1000");
  expect_refused(spec, file, "its row in checkpoints at step");
}

TEST(CheckpointCheck, ACheckpointBeyondTheRunsWindowIsRefused) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = interrupted_run(file);
  const std::uint64_t step = std::stoull(scalar(file, "SELECT step FROM checkpoints"));
  std::vector<std::uint8_t> bytes = blob_of(file);
  // Row and bytes agree on a step past the run's end: no run of this spec stands there. The
  // blob's own CRC-32C (its last 4 bytes) is made anew, as a writer with this bug would make it.
  const std::uint64_t beyond = spec.protocol.total_steps() + 1000;
  std::memcpy(bytes.data() + step_offset(bytes, step), &beyond, sizeof beyond);
  const std::uint32_t sealed = engine::crc32c(bytes.data(), bytes.size() - 4);
  std::memcpy(bytes.data() + bytes.size() - 4, &sealed, sizeof sealed);
  set_blob(file, bytes, Checksum::none);
  test_support::raw_execute(file, "UPDATE checkpoints SET step = " + std::to_string(beyond));
  expect_refused(spec, file, "beyond the run's last step");
}

TEST(CheckpointCheck, AnIntactCheckpointResumesToTheStoreOfARunInOneGo) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  const RunSpec spec = interrupted_run(file);
  const RunResult resumed = execute_run(spec, file);  // its checksum is that of its blob
  EXPECT_EQ(resumed.outcome, RunOutcome::completed);
  EXPECT_GT(resumed.resumed_from_step, 0u);
  const auto whole = dir / "whole.sqlite";
  const RunResult once = execute_run(spec, whole);
  EXPECT_EQ(resumed.summary.samples, once.summary.samples);
  EXPECT_EQ(scalar(file, "SELECT count(*) || ' ' || sum(step) FROM samples"),
            scalar(whole, "SELECT count(*) || ' ' || sum(step) FROM samples"));
}

}  // namespace
}  // namespace spinshear::schema
