#pragma once
// The collisions as a store keeps them (docs/schema.md, `collisions`). A run stores its rows in
// one of two tables, chosen by record.collision_precision:
//   - `collision_rows` (single, the default; schema versions 12 and 13): a rowid table keyed
//     (run - 1) << 32 | collision_id, appended in key order so that its pages are full, with
//     pairs of float32 bits in one 64-bit integer, the two normals as angles on a 24-bit grid
//     and the two disks as one integer i * N + j: about 55 B a row;
//   - `collision_rows_double` (double): every value a REAL, as the store kept them up to schema
//     version 7 (whose `collisions` table it is, renamed): about 117 B a row.
// The view `collisions` shows both in physical units. Programs read them through
// CollisionCursor, which also reads, as they are, the `collision_rows` of versions 8 to 12 and
// the `collisions` table of version 7 or older, in a store opened read-only.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/engine/collision.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

enum class CollisionPrecision { single, full };
/// "single" or "double": the values of record.collision_precision.
std::string_view to_string(CollisionPrecision precision);
std::optional<CollisionPrecision> parse_collision_precision(std::string_view text);

/// The bits of the float32 nearest to `value` as a signed 32-bit integer (what collision_rows
/// holds); NaN and infinities have none (stored as NULL).
std::optional<std::int32_t> float32_bits(double value);
/// The float32 whose bits `bits` are, as a double: exactly what the view `collisions` computes.
double from_float32_bits(std::int64_t bits);

/// Two float32 roundings in one integer of collision_rows: the bits of `high` (signed) times
/// 2^32 plus those of `low` (unsigned). A value float32 cannot hold (NaN, infinite, beyond its
/// range) is a quiet NaN's bits, which the view shows as NULL.
std::int64_t float32_pair(double high, double low);
/// The halves of such a pair, as doubles (NaN where the view has NULL).
double float32_high(std::int64_t pair);
double float32_low(std::int64_t pair);

/// A normal's angle on collision_rows' grid of pi / 2^23 rad, rounded to the nearest point:
/// within 1.9e-7 rad of `phi` (about float32's half-ulp at pi).
inline constexpr double kAngleUnit = 3.7450702829239286e-07;  // pi / 2^23
/// The column `angles`: the pre-collisional angle's units in [-2^23, 2^23) times 2^24 plus the
/// post-collisional one's in [0, 2^24) (0 for an incomplete collision).
std::int64_t angle_pair(double pre_phi, double post_phi, bool complete);
double pre_angle(std::int64_t angles);   ///< in [-pi, pi)
double post_angle(std::int64_t angles);  ///< in [0, 2 pi)

/// The column `pair` (schema version 13): i * N + j for the disks i < j of a run of N disks, 3
/// bytes where i and j took 4 (and a header byte more) up to N = 2896.
std::int64_t pair_column(std::int64_t i, std::int64_t j, std::int64_t particles);

/// The column `steps`: contact_steps * 32 + interference when interference < 32, otherwise
/// -(contact_steps * 65536 + interference), so that both take two bytes in most rows.
std::int64_t steps_column(std::int64_t contact_steps, std::int64_t interference);
std::int64_t contact_steps_of(std::int64_t steps);
std::int64_t interference_of(std::int64_t steps);

/// The key of a collision in collision_rows: (run - 1) << 32 | collision_id, for run >= 1 and
/// collision_id in [0, 2^32). Run 1, the only run of a run store, keys its rows by their ids.
inline constexpr std::int64_t kCollisionIdLimit = std::int64_t{1} << 32;
std::int64_t collision_key(std::int64_t run, std::int64_t collision_id);

/// One collision as the view `collisions` shows it (NaN where the view has NULL).
struct StoredCollision {
  std::int64_t collision_id = 0;
  std::int64_t i = 0, j = 0;
  std::int64_t first_step = 0, last_step = 0;
  engine::ContactKinematics pre, post;
  double max_overlap = 0;
  std::int64_t interference = 0;
  bool complete = false;
  double theta = 0;  ///< atan(|pre.xi_t| / pre.xi_n); NaN when pre.xi_n ≤ 0
  /// The collision's energy books (schema version 9, docs/schema.md), read with
  /// CollisionFields::all; NaN where the view has NULL (collisions stored before).
  double friction_work = 0, normal_work = 0, spring_energy = 0;
};

/// β = −ξ̌_t / ξ_t of a complete collision with ξ_t ≠ 0 (physics.md §7), as the view
/// collisions_derived defines it; NaN otherwise (NaN post values give NaN).
double roughness(const StoredCollision& c);

/// What a cursor reads: every column, or those the collision statistics need (first_step,
/// pre.xi_n, pre.xi_t, post.xi_t, interference, complete and theta; the others stay 0).
enum class CollisionFields { all, statistics };

/// The number of a run's collisions and where they lie.
struct CollisionRange {
  std::uint64_t collisions = 0;
  std::int64_t first_collision_id = 0, last_collision_id = 0;
  std::int64_t first_step_min = 0, first_step_max = 0;  ///< of the run's rows (0 without rows)
};
/// From the table collision_ranges (written when a run completes and by merge), or, for a run
/// without a row there (not complete, or in a store of version 7 or older), from its rows.
CollisionRange collision_range(Store& store, std::int64_t run);

/// A span of collision ids, both ends included.
struct CollisionIds {
  std::int64_t first = 0, last = 0;
};
/// The keys in collision_rows of run `run`'s collision ids `ids` (by default all it may have).
CollisionIds collision_keys(std::int64_t run, CollisionIds ids = {0, kCollisionIdLimit - 1});

/// The collisions of one run in the order the engine closed them, decoded from whichever table
/// holds them: all of them, or those whose collision_id lies in `ids` (a slice of the run, for
/// readers that split a run between threads).
class CollisionCursor {
 public:
  CollisionCursor(Store& store, std::int64_t run, CollisionFields fields = CollisionFields::all,
                  std::optional<CollisionIds> ids = std::nullopt);
  /// The next collision into `row`; false at the end.
  bool next(StoredCollision& row);

 private:
  enum class Layout { packed, single, full, legacy };
  Statement rows_;
  Layout layout_ = Layout::packed;
  CollisionFields fields_;
  bool energy_ = false;  ///< the store has the energy books (schema version 9)
  bool books_ = true;    ///< the run booked them (its packed rows hold zeros in their place else)
};

/// The per-run aggregates of a fresh run's rows, summed by its writer as it binds them (single
/// precision, the values collision_rows holds), so that the run's completion neither reads its
/// rows back nor sums them after the last step: what does not depend on the time blocks (the
/// counts, the β of each ϑ bin and their histogram, roughness_by_angle and roughness_by_run) is
/// summed at once; the blocks divide the span of first_step the run ends with, so each row is
/// kept for them (24 B: first_step, ξ_t before and after, n_int, completeness and its ϑ bin)
/// and the completion adds only those. The same arithmetic in the same order as the pass over
/// the table (write_collision_aggregates), so both store the same bits.
class RunningCollisionAggregates {
 public:
  explicit RunningCollisionAggregates(std::int64_t run);
  ~RunningCollisionAggregates();
  RunningCollisionAggregates(RunningCollisionAggregates&&) noexcept;
  RunningCollisionAggregates& operator=(RunningCollisionAggregates&&) noexcept;

  /// The next row in collision_id order (from 1), as bind_collision_row binds it.
  void add(const engine::CollisionRecord& c, std::int64_t first_step);
  std::size_t rows() const;
  /// Bytes a row keeps.
  static constexpr std::size_t kRowBytes = 24;

  struct State;

 private:
  friend CollisionRange write_collision_aggregates(Store&, std::int64_t,
                                                   const std::optional<CollisionRange>&,
                                                   RunningCollisionAggregates*);
  std::unique_ptr<State> state_;
};

/// Writes the run's row of collision_ranges, its rows of roughness_by_angle and
/// roughness_by_run (the views collision_roughness_by_angle and _by_run; docs/schema.md) and its
/// collision sums (collision_sums.hpp) from its collisions as stored, replacing any earlier ones,
/// in one pass over them. The sums' time blocks divide the span of their first_step: `known`
/// gives it (the count and first_step_min, _max; the run writer keeps it as it writes the rows),
/// or, without it, a read of the first_step column comes first. A `known` that is not the rows'
/// costs a second pass, never a wrong sum. `running`, when given, has summed every row of the
/// run (a fresh run's writer): the table is then not read, and `running` is used up. Returns
/// the range.
CollisionRange write_collision_aggregates(Store& store, std::int64_t run,
                                          const std::optional<CollisionRange>& known = {},
                                          RunningCollisionAggregates* running = nullptr);

/// Every collision of `run` with f(const StoredCollision&).
template <class F>
void for_each_collision(Store& store, std::int64_t run, CollisionFields fields, F&& f) {
  CollisionCursor cursor(store, run, fields);
  StoredCollision row;
  while (cursor.next(row)) f(row);
}

}  // namespace spinshear::schema
