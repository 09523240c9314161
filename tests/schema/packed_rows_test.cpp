// The collision rows of schema versions 12 and 13 (collision_rows.hpp, docs/schema.md): the packing
// of the values into the columns, its stated rounding, and the view `collisions` decoding every
// column as the programs' CollisionCursor does, to the bit, for the edge cases of each.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/store.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::TempDir;
constexpr double kPi = std::numbers::pi;
const double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(PackedRows, AnglesLieOnTheGridWithinHalfAUnitAndWrapAtPi) {
  for (const double phi : {0.0, 1e-9, -1e-9, 0.5, -2.0, 3.0, kPi, -kPi, std::nextafter(kPi, 0.0),
                           -std::nextafter(kPi, 0.0), 1.234567890123}) {
    SCOPED_TRACE(phi);
    const std::int64_t both = angle_pair(phi, phi, true);
    const double pre = pre_angle(both), post = post_angle(both);
    EXPECT_GE(pre, -kPi);
    EXPECT_LT(pre, kPi);
    EXPECT_GE(post, 0.0);
    EXPECT_LT(post, 2 * kPi);
    // The same direction within half a unit of pi / 2^23 (1.87e-7 rad).
    for (const double decoded : {pre, post}) {
      EXPECT_LE(std::abs(std::remainder(decoded - phi, 2 * kPi)), 0.5 * kAngleUnit * (1 + 1e-9));
      EXPECT_NEAR(std::cos(decoded), std::cos(phi), 0.5 * kAngleUnit);
      EXPECT_NEAR(std::sin(decoded), std::sin(phi), 0.5 * kAngleUnit);
    }
  }
  EXPECT_EQ(kAngleUnit, kPi / 8388608.0);
  // pi and -pi are one direction, the grid's -2^23.
  EXPECT_EQ(angle_pair(kPi, 0.0, false), angle_pair(-kPi, 0.0, false));
  EXPECT_EQ(pre_angle(angle_pair(kPi, 0.0, false)), -kPi);
  // Incomplete: the second half is 0.
  EXPECT_EQ(angle_pair(1.0, 2.0, false) & ((std::int64_t{1} << 24) - 1), 0);
}

TEST(PackedRows, PairsOfFloat32KeepEachHalfsBitsAndMarkNonNumbers) {
  const std::vector<double> values = {0.0,    -0.0,   1.0,  -1.0, 0.1,  -3.5e-7, 1e-40,
                                      -1e-40, 3.4e38, -2.5, 1e39, kNan, INFINITY};
  for (const double high : values)
    for (const double low : values) {
      const std::int64_t pair = float32_pair(high, low);
      for (const auto& [value, decoded] :
           {std::pair{high, float32_high(pair)}, std::pair{low, float32_low(pair)}}) {
        const auto bits = float32_bits(value);
        if (!bits) {
          EXPECT_TRUE(std::isnan(decoded)) << value;
        } else {
          EXPECT_EQ(decoded, from_float32_bits(*bits)) << value;
          EXPECT_EQ(decoded, static_cast<double>(static_cast<float>(value == 0 ? 0.0 : value)));
        }
      }
    }
  // Both zero: the integer 0, which SQLite stores in no bytes.
  EXPECT_EQ(float32_pair(0.0, -0.0), 0);
}

TEST(PackedRows, StepsAndInterferenceShareAColumnAndWidenBeyond31) {
  for (const std::int64_t steps : {1, 2, 261, 4466, 100000, 5000000})
    for (const std::int64_t n : {0, 1, 7, 31, 32, 40, 65535}) {
      const std::int64_t column = steps_column(steps, n);
      EXPECT_EQ(contact_steps_of(column), steps) << steps << " " << n;
      EXPECT_EQ(interference_of(column), n) << steps << " " << n;
      EXPECT_EQ(column < 0, n >= 32);
    }
  EXPECT_EQ(steps_column(261, 3), 261 * 32 + 3);  // two bytes
}

// The view and the cursor, on rows made of the edge cases, in runs 1 and 2 of one store.
TEST(PackedRows, TheViewShowsWhatTheCursorReadsToTheBit) {
  TempDir dir;
  Store store(dir / "packed.sqlite");
  std::vector<std::int64_t> runs;
  for (const char* id : {"one", "two"}) {
    runs.push_back(test_support::insert_synthetic_run(store, id, 0.8, 0.3, 1e-3, 0.0));
    store.execute("UPDATE runs SET collision_precision = 'single' WHERE run = " +
                  std::to_string(runs.back()));
  }
  ASSERT_EQ(runs, (std::vector<std::int64_t>{1, 2}));
  struct Case {
    double pre_phi, pre_xi_n, pre_xi_t, post_phi, post_xi_n, post_xi_t, overlap, friction, normal,
        spring;
    bool complete;
    std::int64_t steps, interference;
  };
  const std::vector<Case> cases = {
      {0.3, 1.5, -0.25, 0.31, -1.2, 0.2, 1e-3, 2e-4, 0.0, 0.0, true, 261, 3},
      {kPi, 0.5, 0.0, -kPi, 0.4, 0.0, 5e-4, 0.0, 1e-5, 0.0, true, 12, 31},
      {-3.0, -0.5, 0.7, -3.1, 0.1, -0.6, 2e-2, 1e-6, 3e-6, 4e-7, true, 4466, 32},
      {1e-8, 0.0, 1e-40, 0.0, 0.0, 0.0, 1e-3, kNan, kNan, kNan, false, 100000, 70},
      {2.0, kNan, 1.0, 2.1, 1.0, kNan, 3e-3, 1.0, 2.0, 3.0, true, 1, 0},
  };
  Statement insert = store.prepare(
      "INSERT INTO collision_rows (row_key, pair, first_step, steps, pre_xi, post_xi, angles, "
      "friction_overlap, spring_normal) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  // The pairs of disks (k, N - 1 - k): the first and the last of the numbering i * N + j.
  Statement particles = store.prepare("SELECT N FROM runs WHERE run = 1");
  ASSERT_TRUE(particles.step());
  const std::int64_t n = particles.column_int(0);
  ASSERT_GT(n, static_cast<std::int64_t>(2 * cases.size()));
  auto disk_j = [n](std::size_t k) { return n - 1 - static_cast<std::int64_t>(k); };
  for (const std::int64_t run : runs)
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const Case& c = cases[k];
      insert.bind(1, collision_key(run, static_cast<std::int64_t>(k) + 1));
      insert.bind(2, pair_column(static_cast<std::int64_t>(k), disk_j(k), n));
      insert.bind(3, std::int64_t{1000} * static_cast<std::int64_t>(k + 1));
      insert.bind(4, steps_column(c.steps, c.interference));
      insert.bind(5, float32_pair(c.pre_xi_n, c.pre_xi_t));
      if (c.complete)
        insert.bind(6, float32_pair(c.post_xi_n, c.post_xi_t));
      else
        insert.bind_null(6);
      insert.bind(7, angle_pair(c.pre_phi, c.post_phi, c.complete));
      insert.bind(8, float32_pair(c.friction, c.overlap));
      insert.bind(9, float32_pair(c.spring, c.normal));
      insert.run();
    }

  // NULL in the view is NaN in the cursor; every other value the same bits.
  auto same = [](Statement& view, int column, double value) {
    if (view.is_null(column)) return std::isnan(value);
    return !std::isnan(value) && view.column_double(column) == value;
  };
  for (const std::int64_t run : runs) {
    SCOPED_TRACE(run);
    CollisionCursor cursor(store, run);
    Statement view = store.prepare(
        "SELECT collision_id, i, j, first_step, last_step, pre_kx, pre_ky, pre_xi_n, pre_xi_t, "
        "post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete, "
        "friction_work, normal_work, spring_energy, theta FROM collisions WHERE run = ?1 ORDER "
        "BY collision_id");
    view.bind(1, run);
    StoredCollision row;
    std::size_t k = 0;
    while (cursor.next(row)) {
      SCOPED_TRACE(k);
      ASSERT_TRUE(view.step());
      const Case& c = cases.at(k);
      EXPECT_EQ(view.column_int(0), row.collision_id);
      EXPECT_EQ(row.collision_id, static_cast<std::int64_t>(k) + 1);
      EXPECT_EQ(view.column_int(1), row.i);
      EXPECT_EQ(view.column_int(2), row.j);
      EXPECT_EQ(row.i, static_cast<std::int64_t>(k));
      EXPECT_EQ(row.j, disk_j(k));
      EXPECT_EQ(view.column_int(3), row.first_step);
      EXPECT_EQ(view.column_int(4), row.last_step);
      EXPECT_EQ(row.last_step - row.first_step + 1, c.steps);
      EXPECT_EQ(view.column_int(14), row.interference);
      EXPECT_EQ(row.interference, c.interference);
      EXPECT_EQ(view.column_int(15), row.complete ? 1 : 0);
      EXPECT_EQ(row.complete, c.complete);
      const double values[] = {row.pre.kx,    row.pre.ky,    row.pre.xi_n,
                               row.pre.xi_t,  row.post.kx,   row.post.ky,
                               row.post.xi_n, row.post.xi_t, row.max_overlap};
      for (int v = 0; v < 9; ++v) EXPECT_TRUE(same(view, 5 + v, values[v])) << "column " << 5 + v;
      EXPECT_TRUE(same(view, 16, row.friction_work));
      EXPECT_TRUE(same(view, 17, row.normal_work));
      EXPECT_TRUE(same(view, 18, row.spring_energy));
      EXPECT_TRUE(same(view, 19, row.theta));
      // The values are their float32 roundings, the normals within half a grid unit.
      auto f32 = [](double x) { return static_cast<double>(static_cast<float>(x)); };
      EXPECT_TRUE(std::isnan(c.pre_xi_n) ? std::isnan(row.pre.xi_n)
                                         : row.pre.xi_n == f32(c.pre_xi_n));
      EXPECT_EQ(row.pre.xi_t, f32(c.pre_xi_t));
      EXPECT_EQ(row.max_overlap, f32(c.overlap));
      EXPECT_NEAR(row.pre.kx, std::cos(c.pre_phi), 0.5 * kAngleUnit);
      EXPECT_NEAR(row.pre.ky, std::sin(c.pre_phi), 0.5 * kAngleUnit);
      if (c.complete) {
        EXPECT_NEAR(row.post.kx, std::cos(c.post_phi), 0.5 * kAngleUnit);
        EXPECT_NEAR(row.post.ky, std::sin(c.post_phi), 0.5 * kAngleUnit);
        EXPECT_TRUE(std::isnan(c.post_xi_t) ? std::isnan(row.post.xi_t)
                                            : row.post.xi_t == f32(c.post_xi_t));
      } else {
        EXPECT_TRUE(std::isnan(row.post.kx) && std::isnan(row.post.xi_n));
      }
      EXPECT_TRUE(std::isnan(c.friction) ? std::isnan(row.friction_work)
                                         : row.friction_work == f32(c.friction));
      ++k;
    }
    EXPECT_EQ(k, cases.size());
    EXPECT_FALSE(view.step());
  }
  // A run's rows are one range of the key: `WHERE run = 2` reads run 2's rows and no other's.
  Statement plan =
      store.prepare("EXPLAIN QUERY PLAN SELECT count(*) FROM collisions WHERE run = 2");
  std::string steps;
  while (plan.step()) steps += plan.column_text(3) + "\n";
  EXPECT_NE(steps.find("SEARCH c USING INTEGER PRIMARY KEY (rowid>? AND rowid<?)"),
            std::string::npos)
      << steps;
  EXPECT_EQ(store.count("SELECT 1 FROM collisions WHERE run = 2"),
            static_cast<std::int64_t>(cases.size()));
  // A run deleted takes its rows with it (the trigger that stands for version 8's cascade).
  store.execute("DELETE FROM runs WHERE run = 1");
  EXPECT_EQ(store.count("SELECT 1 FROM collision_rows"), static_cast<std::int64_t>(cases.size()));
  EXPECT_EQ(store.count("SELECT 1 FROM collisions WHERE run = 2"),
            static_cast<std::int64_t>(cases.size()));
}

// Every field of a run's collisions as the cursor reads them, doubles as hexadecimal text.
std::vector<std::string> cursor_rows(Store& store) {
  std::vector<std::string> rows;
  CollisionCursor cursor(store, 1);
  StoredCollision c;
  while (cursor.next(c)) {
    char text[1024];
    std::snprintf(text, sizeof text,
                  "%lld %lld %lld %lld %lld %lld %d %a %a %a %a %a %a %a %a %a %a %a %a %a",
                  static_cast<long long>(c.collision_id), static_cast<long long>(c.i),
                  static_cast<long long>(c.j), static_cast<long long>(c.first_step),
                  static_cast<long long>(c.last_step), static_cast<long long>(c.interference),
                  c.complete ? 1 : 0, c.pre.kx, c.pre.ky, c.pre.xi_n, c.pre.xi_t, c.post.kx,
                  c.post.ky, c.post.xi_n, c.post.xi_t, c.max_overlap, c.theta, c.friction_work,
                  c.normal_work, c.spring_energy);
    rows.emplace_back(text);
  }
  return rows;
}

// A store of version 12 (i and j in columns of their own) opened read-only is not migrated: the
// cursor reads its rows as they are, the same as version 13's.
TEST(PackedRows, AVersion12StoreOpenedReadOnlyIsReadAsItIs) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  runner::execute_run(test_support::small_spec(0.5), file);
  std::vector<std::string> today;
  {
    Store store(file, {.read_only = true, .create = false});
    today = cursor_rows(store);
  }
  ASSERT_GT(today.size(), 100u);
  test_support::raw_execute(
      file,
      "DROP VIEW collisions_derived; DROP VIEW collisions; DROP TRIGGER "
      "collision_rows_of_a_deleted_run; CREATE TABLE v12 (row_key INTEGER PRIMARY KEY, i INTEGER "
      "NOT NULL, j INTEGER NOT NULL, first_step INTEGER NOT NULL, steps INTEGER NOT NULL, pre_xi "
      "INTEGER NOT NULL, post_xi INTEGER, angles INTEGER NOT NULL, friction_overlap INTEGER NOT "
      "NULL, spring_normal INTEGER); INSERT INTO v12 SELECT c.row_key, c.pair / r.N, c.pair % "
      "r.N, c.first_step, c.steps, c.pre_xi, c.post_xi, c.angles, c.friction_overlap, "
      "c.spring_normal FROM collision_rows AS c JOIN runs AS r ON r.run = (c.row_key >> 32) + 1; "
      "DROP TABLE collision_rows; ALTER TABLE v12 RENAME TO collision_rows; PRAGMA user_version "
      "= 12");
  Store store(file, {.read_only = true, .create = false});
  EXPECT_EQ(store.schema_version(), 12);
  EXPECT_FALSE(store.has_column("collision_rows", "pair"));
  EXPECT_TRUE(cursor_rows(store) == today);
}

}  // namespace
}  // namespace spinshear::schema
