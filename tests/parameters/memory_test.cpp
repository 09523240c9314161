// Memory before allocation: a scene's memory and a plan's size are estimated before anything
// is allocated, and refused beyond the limit (the machine's memory or --max-memory).
#include <gtest/gtest.h>

#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/run_memory.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using test_support::contains;

TEST(MemoryEstimate, GrowsWithTheDisksAndTheBoxAndTellsInfinityApart) {
  const schema::MemoryEstimate small = schema::estimate_memory(0.7, 100.0, 5.0);
  const schema::MemoryEstimate large = schema::estimate_memory(0.7, 1000.0, 5.0);
  EXPECT_NEAR(small.particles, 0.7 * 1e4 / M_PI, 1e-9);
  EXPECT_NEAR(large.bytes - small.bytes,
              schema::kBytesPerDisk * (large.particles - small.particles) +
                  schema::kBytesPerArea * (1e6 - 1e4) + schema::kBytesPerProfileBin * 180.0,
              1e-3);
  EXPECT_TRUE(std::isinf(schema::estimate_memory(0.7, 1e308, 5.0).particles));
  EXPECT_GT(schema::machine_memory_bytes(), 0.0);
  EXPECT_EQ(schema::parse_memory_size("64G"), 64.0 * 1024 * 1024 * 1024);
  EXPECT_EQ(schema::parse_memory_size("1000"), 1000.0);
  EXPECT_THROW(schema::parse_memory_size(""), engine::SceneError);
  EXPECT_THROW(schema::parse_memory_size("-1G"), engine::SceneError);
  EXPECT_THROW(schema::parse_memory_size("1Q"), engine::SceneError);
}

// A run that records its collisions in single precision sums them as it writes them (up to
// 48 MiB, schema::RunWriter); one in double precision, or without collisions, does not.
TEST(MemoryEstimate, CountsTheRowsACompletionSums) {
  schema::RunSpec spec;
  const double without = schema::estimate_memory(spec).bytes;
  spec.record.collisions = true;
  EXPECT_NEAR(schema::estimate_memory(spec).bytes - without, schema::kWrittenCollisionBytes, 1.0);
  EXPECT_EQ(schema::kWrittenCollisionBytes, 48.0 * (1 << 20));
  spec.record.collisions_in_double = true;
  EXPECT_EQ(schema::estimate_memory(spec).bytes, without);
}

TEST(MemoryEstimate, ALimitRefusesTheSceneNamingTheBoxNAndTheEstimate) {
  const schema::GivenValues given{{"box", 1000.0}};
  EXPECT_NO_THROW(schema::resolve(given, {1024.0 * 1024 * 1024}));
  try {
    schema::resolve(given, {100.0 * 1024 * 1024});
    ADD_FAILURE() << "accepted";
  } catch (const engine::SceneError& e) {
    EXPECT_EQ(e.key(), "box");
    EXPECT_TRUE(contains(e.what(), "gives N = 2.228e+05 disks, an estimated 171 MB")) << e.what();
  }
}

TEST(MemoryEstimate, ABoxBeyondAnyDiskCountIsRefusedAlikeByTheRegistryAndACampaign) {
  const std::string message =
      "box must be >= 8 [a] and < 5.383e+09 at nu = 0.5 (N = nu L^2 / pi < 2^62 disks), got "
      "1e+308: the box is too large";
  try {
    schema::resolve({{"box", 1e308}, {"nu", 0.5}}, {});
    ADD_FAILURE() << "accepted";
  } catch (const engine::SceneError& e) {
    EXPECT_EQ(e.key(), "box");
    EXPECT_EQ(std::string(e.what()), message);
  }
  const auto errors =
      test_support::errors_of("[campaign]\nseed = 1\n[scene]\nbox = 1e308\n[grid]\nnu = [0.5]\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].key, "scene.box");
  EXPECT_TRUE(contains(errors[0].message, message)) << errors[0].message;
  // A box just below the bound passes this check and meets the memory limit instead.
  try {
    schema::resolve({{"box", 5.38e9}, {"nu", 0.5}}, {});
    ADD_FAILURE() << "accepted";
  } catch (const engine::SceneError& e) {
    EXPECT_TRUE(contains(e.what(), "gives N = 4.607e+18 disks")) << e.what();
  }
}

TEST(MemoryEstimate, ACampaignRunBeyondTheLimitIsAFoldedError) {
  const std::string text =
      "[campaign]\nseed = 1\nreplicas = 2\n[scene]\nbox = 1e6\n[grid]\nnu = [0.5]\n";
  const auto errors = test_support::errors_of(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].key, "scene.box");
  EXPECT_TRUE(contains(errors[0].message, "gives N = ")) << errors[0].message;
  EXPECT_TRUE(contains(errors[0].message, "1 more run has the same error")) << errors[0].message;
}

TEST(MemoryEstimate, AGridOfABillionPointsIsRefusedAtOnce) {
  const std::string huge =
      "[campaign]\nseed = 1\n[grid]\nnu = { from = 0.1, to = 0.8, count = 1000 }\n"
      "mu = { from = 0.1, to = 0.8, count = 1000 }\n"
      "gamma_dot = { from = 0.001, to = 0.01, count = 1000 }\n";
  // Refused from the counts, before a point is made: a grid of 1e9 points expanded would need
  // about 1 TB (kBytesPerPlannedRun each), so reaching the message at all proves it.
  const auto errors = test_support::errors_of(huge);
  const Diagnostic grid = test_support::error_about(errors, "grid");
  EXPECT_TRUE(contains(grid.message, "the grid has 1000000000 runs")) << grid.message;
  EXPECT_TRUE(contains(grid.message, "beyond the limit of")) << grid.message;

  // One range alone beyond the limit is refused before its values are made.
  const auto one = test_support::errors_of(
      "[campaign]\nseed = 1\n[grid]\nnu = { from = 0.1, to = 0.8, count = 1000000000000 }\n");
  EXPECT_TRUE(contains(test_support::error_about(one, "grid.nu").message,
                       "count = 1000000000000 values would need about"));

  // And through the executable, with --max-memory.
  test_support::TempDir dir;
  test_support::write_text(dir / "c.toml",
                           "[campaign]\nseed = 1\n[scene]\nbox = 20\n[grid]\n"
                           "nu = { from = 0.1, to = 0.8, count = 100 }\n"
                           "mu = { from = 0.1, to = 0.8, count = 100 }\n");
  const auto r = test_support::run_spinshear(
      {"plan", (dir / "c.toml").string(), "--rate", "1e6", "--max-memory", "1M"}, dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err,
                       "the grid has 10000 runs (grid points x replicas), a plan of about "
                       "9.77 MB: beyond the limit of 1 MB (--max-memory)"))
      << r.err;
}

}  // namespace
}  // namespace spinshear::runner
