// The derived quantities of the store: theta and beta of each collision (NULL where undefined,
// never NaN), Bagnold-normalised summaries, and the indexes the usual queries use.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/run_store.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

using test_support::dump;
using test_support::scalar;
using test_support::TempDir;

engine::CollisionRecord collision(std::uint32_t i, std::uint64_t first, double xi_n, double xi_t,
                                  double post_xi_t, bool complete = true) {
  engine::CollisionRecord r;
  r.i = i;
  r.j = i + 1;
  r.first_step = first;
  r.last_step = first + 10;
  r.pre = {1.0, 0.0, xi_n, xi_t};
  r.post = {0.0, 1.0, -xi_n, post_xi_t};
  r.max_overlap = 0.01;
  r.interference = i;
  r.complete = complete;
  return r;
}

double number(const std::string& text) {
  return text == "NULL" ? NAN : std::stod(text);
}

TEST(Views, ThetaAndBetaAreDefinedOrNullNeverNaN) {
  TempDir dir;
  const auto file = dir / "synthetic.sqlite";
  {
    Store store(file);
    RunWriter writer(store, run_row(test_support::small_spec()));
    RecordBuffer buffer;
    buffer.on_collision(collision(0, 100, 1.0, 1.0, -0.5));   // ϑ = π/4, β = 0.5
    buffer.on_collision(collision(2, 101, 2.0, -1.0, 0.25));  // ϑ = atan(1/2), β = 0.25
    buffer.on_collision(collision(4, 102, 1.0, 0.0, 0.3));    // ξ_t = 0: ϑ = 0, β undefined
    buffer.on_collision(collision(6, 103, -0.5, 0.2, 0.1));   // ξ_n < 0: ϑ undefined
    buffer.on_collision(collision(8, 104, 0.0, 0.2, 0.1));    // ξ_n = 0: ϑ undefined
    buffer.on_collision(collision(10, 105, 1.0, 3.0, 1.0, false));  // incomplete: β undefined
    writer.commit_checkpoint(buffer, {1, 2, 3}, {105, 1.0, 1});
  }
  const auto rows = dump(file,
                         "SELECT i, theta, theta_undefined, beta, post_xi_t, contact_steps "
                         "FROM collisions_derived ORDER BY collision_id");
  ASSERT_EQ(rows.size(), 6u);
  auto field = [&](std::size_t row, int column) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(rows[row]);
    while (std::getline(in, part, '|')) parts.push_back(part);
    return parts.at(static_cast<std::size_t>(column));
  };
  const double pi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(number(field(0, 1)), pi / 4);
  EXPECT_EQ(field(0, 2), "0");
  EXPECT_DOUBLE_EQ(number(field(0, 3)), 0.5);
  EXPECT_DOUBLE_EQ(number(field(1, 1)), std::atan(0.5));
  EXPECT_DOUBLE_EQ(number(field(1, 3)), 0.25);
  EXPECT_DOUBLE_EQ(number(field(2, 1)), 0.0);
  EXPECT_EQ(field(2, 3), "NULL");
  EXPECT_EQ(field(3, 1), "NULL");
  EXPECT_EQ(field(3, 2), "1");
  EXPECT_EQ(field(4, 1), "NULL");
  EXPECT_EQ(field(4, 2), "1");
  EXPECT_EQ(field(5, 3), "NULL");
  EXPECT_EQ(field(5, 4), "NULL") << "an incomplete collision has no post state";
  EXPECT_EQ(field(0, 5), "11");
}

TEST(Views, StoredThetaIsSQLitesAtanOfTheRawValuesOnARealRun) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  execute_run(test_support::small_spec(), file);
  EXPECT_GT(std::stoi(scalar(file, "SELECT count(*) FROM collisions")), 100);
  EXPECT_EQ(scalar(file,
                   "SELECT count(*) FROM collisions WHERE pre_xi_n > 0 AND "
                   "abs(theta - atan(abs(pre_xi_t) / pre_xi_n)) > 1e-15"),
            "0");
  EXPECT_EQ(
      scalar(file,
             "SELECT count(*) FROM collisions_derived WHERE typeof(theta) NOT IN ('real', 'null') "
             "OR theta < 0 OR theta > pi() / 2 OR (theta IS NULL) <> (theta_undefined = 1)"),
      "0");
  EXPECT_EQ(
      scalar(file,
             "SELECT count(*) FROM collisions_derived WHERE typeof(beta) NOT IN ('real', 'null') "
             "OR (beta IS NULL) <> (complete = 0 OR pre_xi_t = 0)"),
      "0");
  // A binary collision (no other contact) of frictional disks only slows the sliding down:
  // beta in [-1, 0], up to the turn of the normal during the contact (physics.md §7). With
  // interference anything goes, and the sign convention shows.
  EXPECT_GT(
      std::stoi(scalar(
          file,
          "SELECT count(*) FROM collisions_derived WHERE interference = 0 AND beta IS NOT NULL")),
      20);
  EXPECT_EQ(scalar(file,
                   "SELECT count(*) FROM collisions_derived WHERE interference = 0 AND (beta < -1 "
                   "OR beta > 0.1)"),
            "0");
}

TEST(Views, BagnoldUnitsDivideByTheRightPowerOfTheShearRate) {
  TempDir dir;
  const auto file = dir / "run.sqlite";
  RunSpec spec = test_support::small_spec(0.5);
  spec.scene.tau = 1e-4;
  const RunResult result = execute_run(spec, file);
  const double g = spec.scene.gamma_dot;
  const auto row = dump(file,
                        "SELECT sigma_plus_tilde, sigma_minus_tilde, p_tilde, Phi_tilde, D_tilde, "
                        "T_t_tilde, T_r_tilde, r, g0, Z, sigma_plus_tilde_stderr, g0_fit_width, "
                        "max_overlap FROM runs_bagnold");
  ASSERT_EQ(row.size(), 1u);
  std::vector<double> v;
  std::istringstream in(row[0]);
  for (std::string part; std::getline(in, part, '|');) v.push_back(number(part));
  const auto& s = result.summary;
  using O = engine::Observable;
  EXPECT_DOUBLE_EQ(v[0], s[O::sigma_plus].mean / (g * g));
  EXPECT_DOUBLE_EQ(v[1], s[O::sigma_minus].mean / (g * g));
  EXPECT_DOUBLE_EQ(v[2], s[O::pressure].mean / (g * g));
  EXPECT_DOUBLE_EQ(v[3], s[O::Phi].mean / (g * g * g));
  EXPECT_DOUBLE_EQ(v[4], s[O::dissipation].mean / (g * g * g));
  EXPECT_DOUBLE_EQ(v[5], s[O::T_t].mean / (g * g));
  EXPECT_DOUBLE_EQ(v[6], s[O::T_r].mean / (g * g));
  EXPECT_DOUBLE_EQ(v[7], s[O::R].mean / g);
  EXPECT_LT(v[7], 0.0) << "a positive torque gives r < 0 (physics.md §4)";
  EXPECT_DOUBLE_EQ(v[8], s.g0.mean);
  EXPECT_DOUBLE_EQ(v[9], s[O::Z].mean);
  EXPECT_DOUBLE_EQ(v[10], s[O::sigma_plus].standard_error / (g * g));
  EXPECT_DOUBLE_EQ(v[11], spec.measurement.g0_fit_width);
  EXPECT_DOUBLE_EQ(v[12], s.max_overlap);
}

TEST(Views, WithoutShearTheBagnoldValuesAreNull) {
  TempDir dir;
  const auto file = dir / "still.sqlite";
  RunSpec spec = test_support::small_spec();
  spec.scene.gamma_dot = 0.0;
  spec.protocol.warmup_steps = 500;
  spec.protocol.measure_steps = 1000;
  execute_run(spec, file);
  EXPECT_EQ(scalar(file, "SELECT b.tau_scaled, b.sigma_plus_tilde, b.r FROM runs_bagnold AS b"),
            "NULL|NULL|NULL");
  EXPECT_EQ(scalar(file, "SELECT count(*) FROM summaries_bagnold WHERE mean_tilde IS NOT NULL"),
            "0");
  EXPECT_GT(
      std::stoi(scalar(file, "SELECT count(*) FROM summaries_bagnold WHERE mean IS NOT NULL")), 0);
}

// Everything of two stores of one state is the same but the runs row (whose identity names what
// differs) and the collisions, which the caller compares.
void expect_same_results_but_collisions(const std::filesystem::path& a,
                                        const std::filesystem::path& b) {
  const auto first = test_support::results_of(a), second = test_support::results_of(b);
  ASSERT_EQ(first.size(), second.size());
  bool in_collisions = false;
  for (std::size_t k = 2; k < first.size(); ++k) {  // after the runs row
    if (first[k].starts_with("-- "))
      in_collisions = first[k].find("FROM collisions") != std::string::npos;
    if (!in_collisions) {
      EXPECT_EQ(first[k], second[k]);
    }
  }
}

// A run without the collisions' energy books (record.collision_books = false) stores, at either
// precision, the rows of the run with them but NULL in friction_work and normal_work (NaN to the
// C++ reader), the same results, in no more room (packed, its works are zeros, which take none),
// and says so in runs.collision_books.
TEST(Views, ARunWithoutTheEnergyBooksStoresTheSameRowsWithNullWorks) {
  for (const bool in_double : {false, true}) {
    SCOPED_TRACE(in_double ? "double" : "single");
    TempDir dir;
    RunSpec spec = test_support::small_spec(0.4);
    spec.record.collisions_in_double = in_double;
    spec.record.collision_books = true;
    execute_run(spec, dir / "booked.sqlite");
    spec.record.collision_books = false;
    execute_run(spec, dir / "unbooked.sqlite");
    expect_same_results_but_collisions(dir / "booked.sqlite", dir / "unbooked.sqlite");
    const std::string others =
        "SELECT collision_id, i, j, first_step, last_step, interference, complete, pre_kx, "
        "pre_ky, pre_xi_n, pre_xi_t, post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, "
        "theta, spring_energy FROM collisions ORDER BY collision_id";
    const auto rows = dump(dir / "booked.sqlite", others);
    ASSERT_GT(rows.size(), 100u);
    EXPECT_EQ(rows, dump(dir / "unbooked.sqlite", others));
    const std::string works =
        "SELECT count(*), count(friction_work), count(normal_work) FROM collisions";
    const std::string all = std::to_string(rows.size());
    EXPECT_EQ(scalar(dir / "booked.sqlite", works), all + "|" + all + "|" + all);
    EXPECT_EQ(scalar(dir / "unbooked.sqlite", works), all + "|0|0");
    EXPECT_EQ(scalar(dir / "booked.sqlite", "SELECT collision_books FROM runs"), "1");
    EXPECT_EQ(scalar(dir / "unbooked.sqlite", "SELECT collision_books FROM runs"), "0");
    for (const bool booked : {true, false}) {
      Store store(dir / (booked ? "booked.sqlite" : "unbooked.sqlite"),
                  StoreOptions{.read_only = true, .create = false});
      CollisionCursor cursor(store, 1);
      StoredCollision c;
      std::size_t read = 0, with_works = 0;
      for (; cursor.next(c); ++read)
        with_works += !std::isnan(c.friction_work) && !std::isnan(c.normal_work);
      EXPECT_EQ(read, rows.size());
      EXPECT_EQ(with_works, booked ? rows.size() : 0u) << (booked ? "booked" : "unbooked");
    }
    const std::string bytes = std::string("SELECT sum(payload) FROM dbstat WHERE name = '") +
                              (in_double ? "collision_rows_double" : "collision_rows") + "'";
    const long long with = std::stoll(scalar(dir / "booked.sqlite", bytes));
    const long long without = std::stoll(scalar(dir / "unbooked.sqlite", bytes));
    if (in_double)
      EXPECT_LE(without, with);
    else  // the friction work's half gone from each row (four bytes or more)
      EXPECT_LE(without, with - 4 * static_cast<long long>(rows.size()));
  }
}

// The same run stored at both precisions: the same physics (summaries and the count of rows),
// and each float32 value of the view within its documented rounding of the double (schema.md,
// "How a collision is stored"): 2^-24 relative, the normals' components 2^-24 pi absolute. The
// C++ cursor decodes the rows to exactly what the view shows.
TEST(Views, CompactRowsAreTheDoubleRowsWithinFloat32Rounding) {
  TempDir dir;
  RunSpec spec = test_support::small_spec(0.4);
  execute_run(spec, dir / "single.sqlite");
  spec.record.collisions_in_double = true;
  execute_run(spec, dir / "double.sqlite");
  expect_same_results_but_collisions(dir / "single.sqlite", dir / "double.sqlite");
  EXPECT_EQ(scalar(dir / "single.sqlite", "SELECT collision_precision FROM runs"), "single");
  EXPECT_EQ(scalar(dir / "double.sqlite", "SELECT collision_precision FROM runs"), "double");
  EXPECT_EQ(scalar(dir / "double.sqlite", "SELECT count(*) FROM collision_rows"), "0");
  const std::string columns =
      "SELECT collision_id, i, j, first_step, last_step, interference, complete, pre_kx, pre_ky, "
      "pre_xi_n, pre_xi_t, post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, theta FROM "
      "collisions ORDER BY collision_id";
  const auto single = dump(dir / "single.sqlite", columns);
  const auto full = dump(dir / "double.sqlite", columns);
  ASSERT_EQ(single.size(), full.size());
  ASSERT_GT(single.size(), 100u);
  const auto fields = [](const std::string& row) {
    std::vector<std::string> out;
    std::size_t start = 0;
    for (std::size_t bar = row.find('|'); bar != std::string::npos; bar = row.find('|', start)) {
      out.push_back(row.substr(start, bar - start));
      start = bar + 1;
    }
    out.push_back(row.substr(start));
    return out;
  };
  const double relative = std::ldexp(1.0, -24), angle = std::ldexp(std::numbers::pi, -24);
  for (std::size_t r = 0; r < single.size(); ++r) {
    const auto a = fields(single[r]), b = fields(full[r]);
    ASSERT_EQ(a.size(), 17u);
    for (std::size_t k = 0; k < 7; ++k) EXPECT_EQ(a[k], b[k]) << "row " << r << " column " << k;
    for (std::size_t k = 7; k < 17; ++k) {
      if (b[k] == "NULL") {
        EXPECT_EQ(a[k], "NULL") << "row " << r << " column " << k;
        continue;
      }
      const double x = number(a[k]), y = number(b[k]);
      const bool component = k == 7 || k == 8 || k == 11 || k == 12;
      const double bound =
          component ? angle * 1.01 : (k == 16 ? 4 * relative : relative) * std::abs(y) * 1.01;
      EXPECT_LE(std::abs(x - y), bound + 1e-300) << "row " << r << " column " << k;
    }
  }
  // The cursor's decoding is the view's, exactly.
  Store store(dir / "single.sqlite", {.read_only = true, .create = false});
  const auto view = dump(dir / "single.sqlite",
                         "SELECT pre_xi_n, post_kx, theta FROM collisions ORDER BY collision_id");
  std::size_t r = 0;
  for_each_collision(store, 1, CollisionFields::all, [&](const StoredCollision& c) {
    ASSERT_LT(r, view.size());
    const auto v = fields(view[r++]);
    EXPECT_EQ(number(v[0]), c.pre.xi_n);
    if (c.complete) {
      EXPECT_EQ(number(v[1]), c.post.kx);
    }
    if (!std::isnan(c.theta)) {
      EXPECT_EQ(number(v[2]), c.theta);
    }
  });
  EXPECT_EQ(r, view.size());
}

TEST(Views, TheUsualQueriesUseTheIndexesOfACampaign) {
  TempDir dir;
  execute_run(test_support::small_spec(0.2), dir / "run.sqlite");
  const auto file = dir / "campaign.sqlite";
  {
    Store campaign(file);
    merge_store(campaign, dir / "run.sqlite");
  }
  const auto plan = [&](const std::string& sql) {
    std::string text;
    for (const auto& row : dump(file, "EXPLAIN QUERY PLAN " + sql)) text += row + "\n";
    return text;
  };
  // A range of theta reads the run's rows and no other's (no index by theta: nothing needs one).
  EXPECT_NE(plan("SELECT count(*) FROM collisions WHERE run = 1 AND theta BETWEEN 0.1 AND 0.2")
                .find("collisions_by_run (run=?)"),
            std::string::npos);
  EXPECT_NE(plan("SELECT * FROM collisions WHERE run = 1 AND first_step > 1000")
                .find("collisions_by_run"),
            std::string::npos);
  EXPECT_NE(plan("SELECT * FROM samples WHERE run = 1 AND step > 1000").find("PRIMARY KEY"),
            std::string::npos);
}

}  // namespace
}  // namespace spinshear::schema
