#pragma once
// Tables of a store read into columns: one contiguous array per column, for programs that want
// a store's rows as arrays (the Python module's DataFrames, docs/python.md) rather than row by
// row. The tables are read as stored (no view), a run at a time by its key; the collisions are
// decoded by CollisionCursor from whichever table holds them, so they read the same from either
// precision and from stores of every schema version.
#include <cstdint>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

enum class ColumnKind { integer, real, text };

/// Memory for `bytes` of a column, and its release: a large column lies in huge pages where the
/// system gives them (a fault per 2 MiB, not per 4 KiB, when the rows are first written).
void* allocate_column(std::size_t bytes);
void free_column(void* p, std::size_t bytes) noexcept;

/// An allocator whose resize() leaves numbers unwritten: a reader sizes a column once and its
/// threads write (and first touch) their own rows, instead of one thread zeroing every page.
template <class T>
struct UnwrittenAllocator : std::allocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = UnwrittenAllocator<U>;
  };
  UnwrittenAllocator() = default;
  template <class U>
  explicit UnwrittenAllocator(const UnwrittenAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocate_column(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { free_column(p, n * sizeof(T)); }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// A column's numbers.
template <class T>
using Values = std::vector<T, UnwrittenAllocator<T>>;

/// One column: the values of its kind, one per row. NULL reads as NaN in a real column and is
/// marked in `missing` in the others.
struct ColumnData {
  std::string name;
  ColumnKind kind = ColumnKind::real;
  Values<std::int64_t> integers;      ///< kind integer
  Values<double> reals;               ///< kind real
  std::vector<std::string> texts;     ///< kind text
  std::vector<std::uint8_t> missing;  ///< integer and text: 1 where NULL; empty when none is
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

/// How read_collisions reads.
struct CollisionReadOptions {
  /// Threads that decode at once, each on its own read-only connection to the store's file
  /// (the calling thread uses `store`); 0: one per core. The result does not depend on it.
  unsigned threads = 0;
  /// The columns to read, by name, in the order wanted; empty: every column of the view.
  std::vector<std::string> columns;
  /// About how many rows a thread reads at a time (0: 2^18): smaller slices share a few long
  /// runs out more evenly, each costs a seek and a statement.
  std::size_t slice_rows = 0;
};

/// The collisions of the runs `runs` as the view collisions_derived shows them (physics.md §7):
/// run, collision_id, i, j, first_step, last_step, contact_steps, pre_kx, pre_ky, pre_xi_n,
/// pre_xi_t, post_kx, post_ky, post_xi_n, post_xi_t, max_overlap, interference, complete,
/// friction_work, normal_work, spring_energy (NaN where the view has NULL: stores before
/// version 9), theta, theta_undefined and beta, each with its unit; the runs in the order given,
/// a run's rows in the order the engine closed them. The runs are cut into slices of
/// consecutive collision ids, sized from collision_range, and the threads fill the slices'
/// rows of the arrays in place. Throws std::invalid_argument naming an unknown column, and
/// StoreError when a slice holds more or fewer rows than its range said (the store changed
/// while it was read).
ColumnTable read_collisions(Store& store, std::span<const std::int64_t> runs,
                            const CollisionReadOptions& options = {});

}  // namespace spinshear::schema
