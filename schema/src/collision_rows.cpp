#include "spinshear/schema/collision_rows.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "collision_insert.hpp"
#include "spinshear/schema/collision_sums.hpp"
#include "spinshear/schema/columns.hpp"

namespace spinshear::schema {

std::string_view to_string(CollisionPrecision precision) {
  return precision == CollisionPrecision::single ? "single" : "double";
}

std::optional<CollisionPrecision> parse_collision_precision(std::string_view text) {
  if (text == "single") return CollisionPrecision::single;
  if (text == "double") return CollisionPrecision::full;
  return std::nullopt;
}

std::optional<std::int32_t> float32_bits(double value) {
  if (!std::isfinite(value)) return std::nullopt;
  const auto rounded = static_cast<float>(value);
  if (!std::isfinite(rounded)) return std::nullopt;  // beyond float32's range
  // −0 as +0: the view's arithmetic has no negative zero.
  if (rounded == 0.0f) return 0;
  return std::bit_cast<std::int32_t>(rounded);
}

double from_float32_bits(std::int64_t bits) {
  return static_cast<double>(std::bit_cast<float>(static_cast<std::int32_t>(bits)));
}

namespace {

// The bits of a quiet NaN: what a pair holds for a value float32 cannot (the view's NULL).
constexpr std::int32_t kNanBits = 0x7fc00000;

std::int32_t bits_or_nan(double value) {
  return float32_bits(value).value_or(kNanBits);
}

// A half's bits as a double: NaN where all exponent bits are set, as the view's NULL.
double half_value(std::uint32_t bits) {
  if ((bits >> 23 & 255u) == 255u) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(std::bit_cast<float>(bits));
}

constexpr std::int64_t kAngleTurn = std::int64_t{1} << 24;  // units in 2 pi

std::int64_t angle_units(double phi) {
  return static_cast<std::int64_t>(std::nearbyint(phi / std::numbers::pi * 8388608.0));
}

}  // namespace

std::int64_t float32_pair(double high, double low) {
  return std::int64_t{bits_or_nan(high)} * (std::int64_t{1} << 32) +
         std::int64_t{std::bit_cast<std::uint32_t>(bits_or_nan(low))};
}

double float32_high(std::int64_t pair) {
  return half_value(static_cast<std::uint32_t>(static_cast<std::uint64_t>(pair) >> 32));
}

double float32_low(std::int64_t pair) {
  return half_value(static_cast<std::uint32_t>(static_cast<std::uint64_t>(pair)));
}

std::int64_t angle_pair(double pre_phi, double post_phi, bool complete) {
  // atan2's angles lie in [-pi, pi]: pi is -pi's direction, so the first wraps into
  // [-2^23, 2^23) and the second into [0, 2^24).
  const std::int64_t half = kAngleTurn / 2;
  const std::int64_t pre =
      ((angle_units(pre_phi) + half) % kAngleTurn + kAngleTurn) % kAngleTurn - half;
  const std::int64_t post =
      complete ? (angle_units(post_phi) % kAngleTurn + kAngleTurn) % kAngleTurn : 0;
  return pre * kAngleTurn + post;
}

// As the view computes them: units * pi() / 8388608 (the division by 2^23 is exact).
double pre_angle(std::int64_t angles) {
  return static_cast<double>(angles >> 24) * std::numbers::pi / 8388608.0;
}

double post_angle(std::int64_t angles) {
  return static_cast<double>(angles & (kAngleTurn - 1)) * std::numbers::pi / 8388608.0;
}

std::int64_t pair_column(std::int64_t i, std::int64_t j, std::int64_t particles) {
  return i * particles + j;
}

std::int64_t steps_column(std::int64_t contact_steps, std::int64_t interference) {
  return interference < 32 ? contact_steps * 32 + interference
                           : -(contact_steps * 65536 + interference);
}

std::int64_t contact_steps_of(std::int64_t steps) {
  return steps >= 0 ? steps >> 5 : (-steps) >> 16;
}

std::int64_t interference_of(std::int64_t steps) {
  return steps >= 0 ? steps & 31 : (-steps) & 65535;
}

std::int64_t collision_key(std::int64_t run, std::int64_t collision_id) {
  return (run - 1) * kCollisionIdLimit + collision_id;
}

CollisionIds collision_keys(std::int64_t run, CollisionIds ids) {
  return {collision_key(run, std::max<std::int64_t>(ids.first, 0)),
          collision_key(run, std::min(ids.last, kCollisionIdLimit - 1))};
}

double roughness(const StoredCollision& c) {
  return c.complete && c.pre.xi_t != 0.0 ? -c.post.xi_t / c.pre.xi_t
                                         : std::numeric_limits<double>::quiet_NaN();
}

namespace {

// The table that holds the run's rows in a store of version 8 or later.
bool run_stores_double(Store& store, std::int64_t run) {
  Statement s = store.prepare("SELECT collision_precision FROM runs WHERE run = ?");
  s.bind(1, run);
  return s.step() && s.column_text(0) == "double";
}

double nan() {
  return std::numeric_limits<double>::quiet_NaN();
}

// Whether the run booked its collisions' energy work (runs.collision_books, schema version 14;
// the runs before it did).
bool run_books(Store& store, std::int64_t run) {
  if (!store.has_column("runs", "collision_books")) return true;
  Statement s = store.prepare("SELECT collision_books FROM runs WHERE run = ?");
  s.bind(1, run);
  return !s.step() || s.column_int(0) != 0;
}

// collision_rows as schema version 12 keeps it (a store opened read-only is not migrated).
bool packed_rows(Store& store) {
  return store.has_column("collision_rows", "row_key");
}

// N of the run, which numbers its pairs of disks (pair_column).
std::int64_t run_particles(Store& store, std::int64_t run) {
  Statement s = store.prepare("SELECT N FROM runs WHERE run = ?");
  s.bind(1, run);
  if (!s.step() || s.column_int(0) < 1)
    throw StoreError(store.path(), "run " + std::to_string(run) +
                                       " has no disks to number its "
                                       "collisions' pairs by");
  return s.column_int(0);
}

double theta_of(double xi_n, double xi_t) {
  return xi_n > 0.0 ? std::atan(std::abs(xi_t) / xi_n) : nan();
}

}  // namespace

CollisionRange collision_range(Store& store, std::int64_t run) {
  CollisionRange range;
  const bool ranges = store.has_table("collision_ranges");
  if (ranges) {
    Statement s = store.prepare(
        "SELECT collisions, first_collision_id, last_collision_id, first_step_min, "
        "first_step_max FROM collision_ranges WHERE run = ?");
    s.bind(1, run);
    if (s.step()) {
      range.collisions = static_cast<std::uint64_t>(s.column_int(0));
      range.first_collision_id = s.column_int(1);
      range.last_collision_id = s.column_int(2);
      range.first_step_min = s.column_int(3);
      range.first_step_max = s.column_int(4);
      return range;
    }
  }
  const bool by_key = ranges && !run_stores_double(store, run) && packed_rows(store);
  const char* table = !ranges                         ? "collisions"
                      : run_stores_double(store, run) ? "collision_rows_double"
                                                      : "collision_rows";
  Statement s =
      by_key ? store.prepare(
                   "SELECT count(*), min(row_key & 4294967295), max(row_key & 4294967295), "
                   "min(first_step), max(first_step) FROM collision_rows WHERE row_key BETWEEN ?2 "
                   "AND ?3")
             : store.prepare(std::string("SELECT count(*), min(collision_id), max(collision_id), "
                                         "min(first_step), max(first_step) FROM ") +
                             table + " WHERE run = ?1");
  if (by_key) {
    const CollisionIds keys = collision_keys(run);
    s.bind(2, keys.first).bind(3, keys.last);
  } else {
    s.bind(1, run);
  }
  if (s.step() && s.column_int(0) > 0) {
    range.collisions = static_cast<std::uint64_t>(s.column_int(0));
    range.first_collision_id = s.column_int(1);
    range.last_collision_id = s.column_int(2);
    range.first_step_min = s.column_int(3);
    range.first_step_max = s.column_int(4);
  }
  return range;
}

CollisionCursor::CollisionCursor(Store& store, std::int64_t run, CollisionFields fields,
                                 std::optional<CollisionIds> ids)
    : fields_(fields) {
  const bool statistics = fields == CollisionFields::statistics;
  // The energy books, in stores of version 9 on (NULL in older stores' columns: NaN).
  const bool packed = packed_rows(store);
  energy_ = !statistics && (packed || store.has_column("collision_rows", "friction_work"));
  const std::string energy = energy_ ? ", friction_work, normal_work, spring_energy" : "";
  std::string sql;
  if (!store.has_table("collision_ranges")) {
    layout_ = Layout::legacy;
    sql = statistics ? "SELECT collision_id, first_step, interference, complete, pre_xi_n, "
                       "pre_xi_t, post_xi_t FROM collisions"
                     : "SELECT collision_id, first_step, interference, complete, pre_xi_n, "
                       "pre_xi_t, post_xi_t, i, j, last_step, pre_kx, pre_ky, post_kx, post_ky, "
                       "post_xi_n, max_overlap" +
                           energy + " FROM collisions";
  } else if (run_stores_double(store, run)) {
    layout_ = Layout::full;
    sql = statistics ? "SELECT collision_id, first_step, interference, complete, pre_xi_n, "
                       "pre_xi_t, post_xi_t FROM collision_rows_double"
                     : "SELECT collision_id, first_step, interference, complete, pre_xi_n, "
                       "pre_xi_t, post_xi_t, i, j, last_step, pre_kx, pre_ky, post_kx, post_ky, "
                       "post_xi_n, max_overlap" +
                           energy + " FROM collision_rows_double";
  } else if (packed) {
    layout_ = Layout::packed;
    books_ = run_books(store, run);
    sql = "SELECT row_key, first_step, steps, pre_xi, post_xi";
    if (!statistics) {
      // The disks i and j from version 13's pair (a version-12 store read as it is has both).
      std::string disks = "i, j";
      if (store.has_column("collision_rows", "pair")) {
        const std::string n = std::to_string(run_particles(store, run));
        disks = "pair / " + n + ", pair % " + n;
      }
      sql += ", " + disks + ", angles, friction_overlap, spring_normal";
    }
    sql += " FROM collision_rows";
  } else {
    layout_ = Layout::single;
    sql = statistics ? "SELECT collision_id, first_step, interference, complete, pre_xi_n, "
                       "pre_xi_t, post_xi_t FROM collision_rows"
                     : "SELECT collision_id, first_step, interference, complete, pre_xi_n, "
                       "pre_xi_t, post_xi_t, i, j, contact_steps, pre_phi, post_phi, post_xi_n, "
                       "max_overlap" +
                           energy + " FROM collision_rows";
  }
  if (layout_ == Layout::packed) {
    // By the key range of the run (or of its slice): its rows in engine order, no other's.
    const CollisionIds keys =
        collision_keys(run, ids.value_or(CollisionIds{0, kCollisionIdLimit - 1}));
    sql += " WHERE row_key BETWEEN ?1 AND ?2 ORDER BY row_key";
    rows_ = store.prepare(sql);
    rows_.bind(1, keys.first).bind(2, keys.last);
    return;
  }
  if (layout_ == Layout::single) {
    // By the key (run, collision_id): the run's rows in engine order, and no other's.
    sql += ids ? " WHERE run = ?1 AND collision_id BETWEEN ?2 AND ?3 ORDER BY collision_id"
               : " WHERE run = ?1 ORDER BY collision_id";
    rows_ = store.prepare(sql);
    rows_.bind(1, run);
    if (ids) rows_.bind(2, ids->first).bind(3, ids->last);
    return;
  }
  // By the rowid range, in file order ("+run": not by an index on run).
  const CollisionRange range = collision_range(store, run);
  sql += " WHERE collision_id BETWEEN ?2 AND ?3 AND +run = ?1 ORDER BY collision_id";
  rows_ = store.prepare(sql);
  rows_.bind(1, run);
  rows_.bind(2, ids ? std::max(ids->first, range.first_collision_id) : range.first_collision_id);
  rows_.bind(3, ids ? std::min(ids->last, range.last_collision_id) : range.last_collision_id);
  if (range.collisions == 0) rows_.bind(2, std::int64_t{1}).bind(3, std::int64_t{0});
}

namespace {

// One row of collision_rows (schema version 12), the columns of the cursor's SELECT: row_key,
// first_step, steps, pre_xi, post_xi, then i, j, angles, friction_overlap, spring_normal.
void decode_packed(Statement& s, bool all, bool books, StoredCollision& row) {
  row.collision_id = s.column_int(0) & (kCollisionIdLimit - 1);
  row.first_step = s.column_int(1);
  const std::int64_t steps = s.column_int(2);
  row.interference = interference_of(steps);
  const std::int64_t pre = s.column_int(3);
  row.pre.xi_n = float32_high(pre);
  row.pre.xi_t = float32_low(pre);
  row.complete = !s.is_null(4);
  const std::int64_t post = row.complete ? s.column_int(4) : 0;
  row.post.xi_t = row.complete ? float32_low(post) : nan();
  row.theta = theta_of(row.pre.xi_n, row.pre.xi_t);
  if (!all) return;
  row.post.xi_n = row.complete ? float32_high(post) : nan();
  row.i = s.column_int(5);
  row.j = s.column_int(6);
  row.last_step = row.first_step + contact_steps_of(steps) - 1;
  const std::int64_t angles = s.column_int(7);
  const double pre_phi = pre_angle(angles);
  row.pre.kx = std::cos(pre_phi);
  row.pre.ky = std::sin(pre_phi);
  if (row.complete) {
    const double post_phi = post_angle(angles);
    row.post.kx = std::cos(post_phi);
    row.post.ky = std::sin(post_phi);
  } else {
    row.post.kx = row.post.ky = nan();
  }
  const std::int64_t friction_overlap = s.column_int(8);
  row.friction_work = float32_high(friction_overlap);
  row.max_overlap = float32_low(friction_overlap);
  if (s.is_null(9)) {
    row.spring_energy = row.normal_work = nan();
  } else {
    const std::int64_t spring_normal = s.column_int(9);
    row.spring_energy = float32_high(spring_normal);
    row.normal_work = float32_low(spring_normal);
  }
  if (!books) row.friction_work = row.normal_work = nan();  // zeros in place of the books
}

}  // namespace

bool CollisionCursor::next(StoredCollision& row) {
  if (!rows_.step()) return false;
  Statement& s = rows_;
  if (layout_ == Layout::packed) {
    decode_packed(s, fields_ == CollisionFields::all, books_, row);
    return true;
  }
  row.collision_id = s.column_int(0);
  row.first_step = s.column_int(1);
  row.interference = s.column_int(2);
  row.complete = s.column_int(3) != 0;
  const bool single = layout_ == Layout::single;
  auto real = [&](int column) {
    if (s.is_null(column)) return nan();
    return single ? from_float32_bits(s.column_int(column)) : s.column_double(column);
  };
  row.pre.xi_n = real(4);
  row.pre.xi_t = real(5);
  row.post.xi_t = real(6);
  row.theta = theta_of(row.pre.xi_n, row.pre.xi_t);
  if (fields_ == CollisionFields::statistics) return true;
  auto read_energy = [&](int first) {
    row.friction_work = energy_ ? real(first) : nan();
    row.normal_work = energy_ ? real(first + 1) : nan();
    row.spring_energy = energy_ ? real(first + 2) : nan();
  };
  row.i = s.column_int(7);
  row.j = s.column_int(8);
  if (single) {
    row.last_step = row.first_step + s.column_int(9) - 1;
    const double pre_phi = real(10), post_phi = real(11);
    row.pre.kx = std::cos(pre_phi);
    row.pre.ky = std::sin(pre_phi);
    row.post.kx = std::cos(post_phi);
    row.post.ky = std::sin(post_phi);
    row.post.xi_n = real(12);
    row.max_overlap = real(13);
    read_energy(14);
  } else {
    row.last_step = s.column_int(9);
    row.pre.kx = real(10);
    row.pre.ky = real(11);
    row.post.kx = real(12);
    row.post.ky = real(13);
    row.post.xi_n = real(14);
    row.max_overlap = real(15);
    read_energy(16);
  }
  return true;
}

namespace {

// The robust roughness estimators of one group of β (physics.md §8), as 0002's views defined
// them: the mean, −Σ ξ̌_t ξ_t / Σ ξ_t² and the median (the mean of the two middle values).
struct RoughnessSums {
  std::vector<double> betas;
  double sum = 0, slip_product = 0, slip_squared = 0;
  void add(double pre_xi_t, double post_xi_t) {
    const double beta = -post_xi_t / pre_xi_t;
    betas.push_back(beta);
    sum += beta;
    slip_product += post_xi_t * pre_xi_t;
    slip_squared += pre_xi_t * pre_xi_t;
  }
  double mean() const { return sum / static_cast<double>(betas.size()); }
  double regression() const { return -slip_product / slip_squared; }
  // By selection (linear), not a sort: the same two middle values.
  double median() {
    const std::size_t n = betas.size();
    const auto middle = betas.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(betas.begin(), middle, betas.end());
    return n % 2 == 1 ? *middle : (*std::max_element(betas.begin(), middle) + *middle) / 2.0;
  }
};

constexpr std::size_t kRoughnessBins = 30;  // of 3 degrees, as the views of 0002
constexpr double kHalfPi = 1.5707963267948966;

}  // namespace

namespace {

// roughness_by_angle's bin of ϑ (30 of 3°, as the views of 0002), −1 where ϑ is undefined.
int roughness_bin(double theta) {
  if (std::isnan(theta)) return -1;
  return static_cast<int>(
      std::min(static_cast<std::size_t>(theta * 30 / kHalfPi), kRoughnessBins - 1));
}

// The range and the roughness estimators of a run's rows, summed in collision_id order.
struct RoughnessAggregates {
  CollisionRange range;
  std::array<RoughnessSums, kRoughnessBins> by_angle;
  RoughnessSums whole;
  void add(std::int64_t id, std::int64_t first_step, int angle_bin, bool complete, double pre_xi_t,
           double post_xi_t) {
    if (range.collisions == 0) {
      range.first_collision_id = id;
      range.first_step_min = range.first_step_max = first_step;
    }
    ++range.collisions;
    range.last_collision_id = id;
    range.first_step_min = std::min(range.first_step_min, first_step);
    range.first_step_max = std::max(range.first_step_max, first_step);
    if (!complete || !(pre_xi_t != 0.0) || std::isnan(post_xi_t)) return;
    whole.add(pre_xi_t, post_xi_t);
    if (angle_bin < 0) return;
    by_angle[static_cast<std::size_t>(angle_bin)].add(pre_xi_t, post_xi_t);
  }
};

void delete_aggregates(Store& store, std::int64_t run) {
  for (const char* table : {"collision_ranges", "roughness_by_angle", "roughness_by_run"}) {
    Statement remove = store.prepare(std::string("DELETE FROM ") + table + " WHERE run = ?");
    remove.bind(1, run);
    remove.run();
  }
}

void write_range(Store& store, std::int64_t run, const CollisionRange& range) {
  if (range.collisions == 0) return;
  Statement insert = store.prepare("INSERT INTO collision_ranges VALUES (?, ?, ?, ?, ?, ?)");
  insert.bind(1, run).bind(2, static_cast<std::int64_t>(range.collisions));
  insert.bind(3, range.first_collision_id).bind(4, range.last_collision_id);
  insert.bind(5, range.first_step_min).bind(6, range.first_step_max);
  insert.run();
}

void write_roughness(Store& store, std::int64_t run, RoughnessAggregates& a) {
  Statement angle = store.prepare("INSERT INTO roughness_by_angle VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  for (std::size_t bin = 0; bin < kRoughnessBins; ++bin) {
    RoughnessSums& sums = a.by_angle[bin];
    if (sums.betas.empty()) continue;
    const auto b = static_cast<double>(bin);
    angle.bind(1, run).bind(2, static_cast<std::int64_t>(bin));
    angle.bind(3, b * kHalfPi / 30).bind(4, (b + 1) * kHalfPi / 30);
    angle.bind(5, static_cast<std::int64_t>(sums.betas.size())).bind(6, sums.mean());
    angle.bind(7, sums.regression()).bind(8, sums.median());
    angle.run();
  }
  if (!a.whole.betas.empty()) {
    Statement insert = store.prepare("INSERT INTO roughness_by_run VALUES (?, ?, ?, ?, ?)");
    insert.bind(1, run).bind(2, static_cast<std::int64_t>(a.whole.betas.size()));
    insert.bind(3, a.whole.mean()).bind(4, a.whole.regression()).bind(5, a.whole.median());
    insert.run();
  }
}

}  // namespace

struct RunningCollisionAggregates::State {
  // What the block sums read of a row: its float32 values and its ϑ bin of the sums
  // (kStoredThetaBins), −1 where ϑ is undefined.
  struct Row {
    std::int64_t first_step;
    float pre_xi_t, post_xi_t;
    std::uint16_t interference;
    bool complete;
    std::int8_t theta_bin;
  };
  static_assert(sizeof(Row) == kRowBytes);

  explicit State(std::int64_t run)
      : sums(run, kStoredThetaBins, kStoredTimeBlocks, CollisionRange{}) {}

  RunCollisionsBuilder sums;  ///< without the block sums until the completion
  RoughnessAggregates roughness;
  std::vector<Row> rows;
};

RunningCollisionAggregates::RunningCollisionAggregates(std::int64_t run)
    : state_(std::make_unique<State>(run)) {}
RunningCollisionAggregates::~RunningCollisionAggregates() = default;
RunningCollisionAggregates::RunningCollisionAggregates(RunningCollisionAggregates&&) noexcept =
    default;
RunningCollisionAggregates& RunningCollisionAggregates::operator=(
    RunningCollisionAggregates&&) noexcept = default;

void RunningCollisionAggregates::add(const engine::CollisionRecord& c, std::int64_t first_step) {
  State& s = *state_;
  // The values as collision_rows holds them, and ϑ of those, as the cursor decodes them.
  const std::int64_t pre = float32_pair(c.pre.xi_n, c.pre.xi_t);
  const double pre_xi_t = float32_low(pre);
  const double post_xi_t = c.complete ? float32_low(float32_pair(c.post.xi_n, c.post.xi_t)) : nan();
  const double theta = theta_of(float32_high(pre), pre_xi_t);
  const std::int64_t bin = s.sums.bin_of(theta);
  s.rows.push_back({first_step, static_cast<float>(pre_xi_t), static_cast<float>(post_xi_t),
                    static_cast<std::uint16_t>(c.interference), c.complete,
                    static_cast<std::int8_t>(bin)});
  s.sums.add_unblocked(bin, c.complete, pre_xi_t, post_xi_t);
  s.roughness.add(static_cast<std::int64_t>(s.rows.size()), first_step, roughness_bin(theta),
                  c.complete, pre_xi_t, post_xi_t);
}

std::size_t RunningCollisionAggregates::rows() const {
  return state_->rows.size();
}

CollisionRange write_collision_aggregates(Store& store, std::int64_t run,
                                          const std::optional<CollisionRange>& known,
                                          RunningCollisionAggregates* running) {
  delete_aggregates(store, run);
  if (running != nullptr) {
    // Summed as the rows were bound: only the block sums are left, over the rows' own span.
    RunningCollisionAggregates::State& s = *running->state_;
    s.sums.set_span(s.roughness.range);
    for (const RunningCollisionAggregates::State::Row& r : s.rows)
      s.sums.add_to_block(r.first_step, r.interference, r.theta_bin, r.complete, r.pre_xi_t,
                          r.post_xi_t);
    write_range(store, run, s.roughness.range);
    write_collision_sums(store, run, s.sums.finish());
    write_roughness(store, run, s.roughness);
    return s.roughness.range;
  }
  const bool single = !run_stores_double(store, run);
  const std::string table = single ? "collision_rows" : "collision_rows_double";
  // The span of first_step first (given, or one column of the rows): the sums' time blocks are
  // parts of it.
  CollisionRange span = known.value_or(CollisionRange{});
  const bool packed = single && packed_rows(store);
  const CollisionIds keys = collision_keys(run);
  // The run's rows: by their key range (schema version 12), or by run.
  const std::string where = packed ? " WHERE row_key BETWEEN ?1 AND ?2" : " WHERE run = ?1";
  auto bind_run = [&](Statement& s) {
    if (packed)
      s.bind(1, keys.first).bind(2, keys.last);
    else
      s.bind(1, run);
  };
  if (!known) {
    Statement s =
        store.prepare("SELECT count(*), min(first_step), max(first_step) FROM " + table + where);
    bind_run(s);
    if (s.step() && s.column_int(0) > 0) {
      span.collisions = static_cast<std::uint64_t>(s.column_int(0));
      span.first_step_min = s.column_int(1);
      span.first_step_max = s.column_int(2);
    }
  }
  RunCollisionsBuilder collision_sums(run, kStoredThetaBins, kStoredTimeBlocks, span);
  RoughnessAggregates roughness;
  // Then the one pass, decoding each row as CollisionCursor does, into every aggregate.
  StoredCollision row;
  Statement rows = store.prepare(
      packed ? "SELECT row_key, first_step, steps, pre_xi, post_xi FROM collision_rows" + where +
                   " ORDER BY row_key"
             : "SELECT collision_id, first_step, complete, pre_xi_n, pre_xi_t, post_xi_t, "
               "interference FROM " +
                   table + where + " ORDER BY collision_id");
  bind_run(rows);
  auto real = [&](int column) {
    if (rows.is_null(column)) return nan();
    return single ? from_float32_bits(rows.column_int(column)) : rows.column_double(column);
  };
  while (rows.step()) {
    if (packed) {
      decode_packed(rows, false, true, row);  // the statistics: no works
    } else {
      row.collision_id = rows.column_int(0);
      row.first_step = rows.column_int(1);
      row.complete = rows.column_int(2) != 0;
      row.pre.xi_n = real(3);
      row.pre.xi_t = real(4);
      row.post.xi_t = real(5);
      row.interference = rows.column_int(6);
      row.theta = theta_of(row.pre.xi_n, row.pre.xi_t);
    }
    collision_sums.add(row);
    roughness.add(row.collision_id, row.first_step, roughness_bin(row.theta), row.complete,
                  row.pre.xi_t, row.post.xi_t);
  }
  const CollisionRange& range = roughness.range;
  const bool same_span = range.collisions == span.collisions &&
                         (range.collisions == 0 || (range.first_step_min == span.first_step_min &&
                                                    range.first_step_max == span.first_step_max));
  RunCollisions stored = collision_sums.finish();
  write_range(store, run, range);
  // A span that was not the rows': the sums again, over the rows' own (from collision_ranges).
  write_collision_sums(
      store, run,
      same_span ? stored : sum_collision_rows(store, run, kStoredThetaBins, kStoredTimeBlocks));
  write_roughness(store, run, roughness);
  return range;
}

int collision_columns(CollisionPrecision precision) {
  return precision == CollisionPrecision::single ? 9 : 20;
}

std::string collision_insert_sql(CollisionPrecision precision, std::size_t rows) {
  std::string sql =
      precision == CollisionPrecision::single
          ? "INSERT INTO collision_rows (row_key, pair, first_step, steps, pre_xi, post_xi, "
            "angles, friction_overlap, spring_normal) VALUES "
          : "INSERT INTO collision_rows_double (run, i, j, first_step, last_step, pre_kx, pre_ky, "
            "pre_xi_n, pre_xi_t, post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, "
            "interference, complete, theta, friction_work, normal_work, spring_energy) VALUES ";
  const int columns = collision_columns(precision);
  for (std::size_t r = 0; r < rows; ++r) {
    sql += r == 0 ? "(" : ", (";
    for (int c = 0; c < columns; ++c) sql.append(c == 0 ? "?" : ", ?");
    sql += ")";
  }
  return sql;
}

void bind_collision_row(Statement& s, int base, CollisionPrecision precision, std::int64_t run,
                        std::int64_t particles, const engine::CollisionRecord& c,
                        std::int64_t first_step, std::int64_t steps, std::int64_t collision_id) {
  if (precision == CollisionPrecision::single) {
    // Schema version 13's packing (collision_rows.hpp): the key, the pair of disks as one
    // integer, pairs of float32 bits, the normals as angles on the 24-bit grid, theta left to
    // the view.
    s.bind(base + 1, collision_key(run, collision_id));
    s.bind(base + 2, pair_column(c.i, c.j, particles));
    s.bind(base + 3, first_step).bind(base + 4, steps_column(steps, c.interference));
    s.bind(base + 5, float32_pair(c.pre.xi_n, c.pre.xi_t));
    if (c.complete)
      s.bind(base + 6, float32_pair(c.post.xi_n, c.post.xi_t));
    else
      s.bind_null(base + 6);
    s.bind(base + 7, angle_pair(std::atan2(c.pre.ky, c.pre.kx),
                                c.complete ? std::atan2(c.post.ky, c.post.kx) : 0.0, c.complete));
    // The energy books (physics.md §12): zeros, as without a spring at e = 1, take no room. A
    // run without them (NaN works) stores zeros too: runs.collision_books says they are NULL.
    auto booked = [](double work) { return std::isnan(work) ? 0.0 : work; };
    s.bind(base + 8, float32_pair(booked(c.friction_work), c.max_overlap));
    s.bind(base + 9, float32_pair(c.spring_energy, booked(c.normal_work)));
    return;
  }
  s.bind(base + 1, run).bind(base + 2, std::int64_t{c.i}).bind(base + 3, std::int64_t{c.j});
  s.bind(base + 4, first_step).bind(base + 5, steps);
  s.bind(base + 6, c.pre.kx)
      .bind(base + 7, c.pre.ky)
      .bind(base + 8, c.pre.xi_n)
      .bind(base + 9, c.pre.xi_t);
  if (c.complete) {
    s.bind(base + 10, c.post.kx).bind(base + 11, c.post.ky).bind(base + 12, c.post.xi_n);
    s.bind(base + 13, c.post.xi_t);
  } else {
    s.bind_null(base + 10).bind_null(base + 11).bind_null(base + 12).bind_null(base + 13);
  }
  s.bind(base + 14, c.max_overlap).bind(base + 15, std::int64_t{c.interference});
  s.bind(base + 16, std::int64_t{c.complete});
  // ϑ = atan(|ξ_t| / ξ_n) ∈ [0, π/2] (physics.md §7), undefined (NULL) when ξ_n ≤ 0.
  if (c.pre.xi_n > 0.0) {
    s.bind(base + 17, std::atan(std::abs(c.pre.xi_t) / c.pre.xi_n));
  } else {
    s.bind_null(base + 17);
  }
  // Its energy books (physics.md §12); a zero takes no room (SQLite stores it as an integer).
  s.bind(base + 18, c.friction_work).bind(base + 19, c.normal_work);
  s.bind(base + 20, c.spring_energy);
}

}  // namespace spinshear::schema
