#pragma once
// The collisions as a store keeps them (docs/schema.md, `collisions`). A run stores its rows in
// one of two tables, chosen by record.collision_precision:
//   - `collision_rows` (single, the default): every real value as the bits of its float32
//     rounding in a 4-byte INTEGER, the unit normal as its angle, the contact's length in steps
//     instead of its last step, no impact angle (the view derives it): about 64 B a row;
//   - `collision_rows_double` (double): every value a REAL, as the store kept them up to schema
//     version 7 (whose `collisions` table it is, renamed): about 117 B a row.
// The view `collisions` shows both in physical units. Programs read them through
// CollisionCursor, which also reads the `collisions` table of a store of version 7 or older
// opened read-only, as it is.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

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
  enum class Layout { single, full, legacy };
  Statement rows_;
  Layout layout_ = Layout::single;
  CollisionFields fields_;
  bool energy_ = false;  ///< the store has the energy books (schema version 9)
};

/// Writes the run's row of collision_ranges, its rows of roughness_by_angle and
/// roughness_by_run (the views collision_roughness_by_angle and _by_run; docs/schema.md) and its
/// collision sums (collision_sums.hpp) from its collisions as stored, replacing any earlier ones,
/// in one pass over them. The sums' time blocks divide the span of their first_step: `known`
/// gives it (the count and first_step_min, _max; the run writer keeps it as it writes the rows),
/// or, without it, a read of the first_step column comes first. A `known` that is not the rows'
/// costs a second pass, never a wrong sum. Returns the range.
CollisionRange write_collision_aggregates(Store& store, std::int64_t run,
                                          const std::optional<CollisionRange>& known = {});

/// Every collision of `run` with f(const StoredCollision&).
template <class F>
void for_each_collision(Store& store, std::int64_t run, CollisionFields fields, F&& f) {
  CollisionCursor cursor(store, run, fields);
  StoredCollision row;
  while (cursor.next(row)) f(row);
}

}  // namespace spinshear::schema
