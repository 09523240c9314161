#pragma once
// Tables of a store read into columns: one contiguous array per column, for programs that want
// a store's rows as arrays (the Python module's DataFrames, docs/python.md) rather than row by
// row. The tables are read as stored (no view), a run at a time by its key; the collisions are
// decoded by CollisionCursor from whichever table holds them, so they read the same from either
// precision and from stores of every schema version.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

enum class ColumnKind { integer, real, text };

/// One column: the values of its kind, one per row. NULL reads as NaN in a real column and is
/// marked in `missing` in the others.
struct ColumnData {
  std::string name;
  ColumnKind kind = ColumnKind::real;
  std::vector<std::int64_t> integers;  ///< kind integer
  std::vector<double> reals;           ///< kind real
  std::vector<std::string> texts;      ///< kind text
  std::vector<std::uint8_t> missing;   ///< integer and text: 1 where the value is NULL
  /// The unit of the values ("" when not known), e.g. "a/t".
  std::string unit;
};

struct ColumnTable {
  std::vector<ColumnData> columns;
  std::size_t rows = 0;
  /// nullptr when the table has no column of that name.
  const ColumnData* find(std::string_view name) const;
};

/// The keys (runs.run) of the store's runs, in key order.
std::vector<std::int64_t> run_keys(Store& store);

/// Every INTEGER, REAL and TEXT column of `table` (a table of the store keyed by run: runs,
/// summaries, run_results, samples, pair_distribution, profiles, particles, ...) for the runs
/// `runs`, in that order, each run's rows in key order. A column's kind is its declared type.
/// Throws std::invalid_argument when the store has no such table (a store of an older schema
/// version may lack one: Store::has_table says).
ColumnTable read_table(Store& store, std::string_view table, std::span<const std::int64_t> runs);

/// The collisions of the runs `runs` as the view collisions_derived shows them (physics.md §7):
/// run, collision_id, i, j, first_step, last_step, contact_steps, pre_kx, pre_ky, pre_xi_n,
/// pre_xi_t, post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete,
/// friction_work, normal_work, spring_energy (NaN where the view has NULL: stores before
/// version 9), theta, theta_undefined and beta, each with its unit; a run's rows in the order
/// the engine closed them.
ColumnTable read_collisions(Store& store, std::span<const std::int64_t> runs);

}  // namespace spinshear::schema
