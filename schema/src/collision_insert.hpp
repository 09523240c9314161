#pragma once
// How RunWriter inserts collision rows into the table of each precision (collision_rows.hpp): the
// INSERT statements' text and the values of one row, in the order of their columns.
#include <cstddef>
#include <cstdint>
#include <string>

#include "spinshear/engine/collision.hpp"
#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

/// Rows per INSERT statement: one statement of 64 rows costs SQLite less than 64 single-row
/// statements (callgrind), and 64 x 20 parameters (the double table's) stay far below its limit.
inline constexpr std::size_t kCollisionsPerInsert = 64;

/// The parameters of one row: 9 (single: the key and the packed columns) or 20 (double).
int collision_columns(CollisionPrecision precision);
/// INSERT INTO the precision's table of `rows` rows of parameters.
std::string collision_insert_sql(CollisionPrecision precision, std::size_t rows);
/// One collision's parameters base + 1 ... base + collision_columns(precision) of such an INSERT;
/// `collision_id` is bound for the single table (keyed by it), the double table numbers its rows.
/// `first_step` and `contact_steps` (last_step for double) are the caller's checked integers;
/// `particles`, the run's N, numbers the pair of disks of the single table.
void bind_collision_row(Statement& s, int base, CollisionPrecision precision, std::int64_t run,
                        std::int64_t particles, const engine::CollisionRecord& c,
                        std::int64_t first_step, std::int64_t steps, std::int64_t collision_id);

}  // namespace spinshear::schema
