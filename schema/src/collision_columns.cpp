// The collisions of a store read into columns, by several threads at once (columns.hpp).
#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/columns.hpp"

namespace spinshear::schema {

namespace {

// The columns of the view collisions_derived, in its order (docs/schema.md), with their units.
struct ViewColumn {
  const char* name;
  ColumnKind kind;
  const char* unit;
};
constexpr ColumnKind kInteger = ColumnKind::integer, kReal = ColumnKind::real;
constexpr std::array<ViewColumn, 24> kView = {{
    {"run", kInteger, "1"},
    {"collision_id", kInteger, "1"},
    {"i", kInteger, "1"},
    {"j", kInteger, "1"},
    {"first_step", kInteger, "steps"},
    {"last_step", kInteger, "steps"},
    {"contact_steps", kInteger, "steps"},
    {"pre_kx", kReal, "1"},
    {"pre_ky", kReal, "1"},
    {"pre_xi_n", kReal, "a/t"},
    {"pre_xi_t", kReal, "a/t"},
    {"post_kx", kReal, "1"},
    {"post_ky", kReal, "1"},
    {"post_xi_n", kReal, "a/t"},
    {"post_xi_t", kReal, "a/t"},
    {"max_overlap", kReal, "a"},
    {"interference", kInteger, "1"},
    {"complete", kInteger, "1"},
    {"friction_work", kReal, "m a^2/t^2"},
    {"normal_work", kReal, "m a^2/t^2"},
    {"spring_energy", kReal, "m a^2/t^2"},
    {"theta", kReal, "rad"},
    {"theta_undefined", kInteger, "1"},
    {"beta", kReal, "1"},
}};

// The view's columns to read, as indexes into kView in the order wanted.
std::vector<std::size_t> selected_columns(const std::vector<std::string>& names) {
  std::vector<std::size_t> chosen;
  if (names.empty()) {
    for (std::size_t k = 0; k < kView.size(); ++k) chosen.push_back(k);
    return chosen;
  }
  for (const auto& name : names) {
    const auto* found = std::find_if(kView.begin(), kView.end(),
                                     [&](const ViewColumn& c) { return name == c.name; });
    if (found == kView.end()) {
      std::string all;
      for (const auto& c : kView) all += (all.empty() ? "" : ", ") + std::string(c.name);
      throw std::invalid_argument("no collision column '" + name + "': the columns are " + all);
    }
    const auto k = static_cast<std::size_t>(found - kView.begin());
    if (std::find(chosen.begin(), chosen.end(), k) != chosen.end())
      throw std::invalid_argument("the collision column '" + name + "' is asked for twice");
    chosen.push_back(k);
  }
  return chosen;
}

// Rows [offset, offset + rows) of the result: the run's collisions with ids in `ids`.
struct Slice {
  std::int64_t run = 0;
  CollisionIds ids;
  std::size_t offset = 0, rows = 0;
};

// The slices of the runs, in the result's order. A run whose ids are consecutive (every run a
// store writes, docs/schema.md "Indexes") is cut into pieces of about `piece` rows; any other is
// one slice of its whole span.
std::vector<Slice> slices_of(Store& store, std::span<const std::int64_t> runs, std::size_t piece,
                             std::size_t& total) {
  std::vector<Slice> slices;
  total = 0;
  for (const std::int64_t run : runs) {
    const CollisionRange range = collision_range(store, run);
    if (range.collisions == 0) continue;
    const auto span =
        static_cast<std::uint64_t>(range.last_collision_id - range.first_collision_id) + 1;
    const std::size_t pieces =
        span == range.collisions ? std::max<std::size_t>(1, range.collisions / piece) : 1;
    const std::size_t each = range.collisions / pieces;
    for (std::size_t p = 0; p < pieces; ++p) {
      Slice s;
      s.run = run;
      s.offset = total + p * each;
      s.rows = p + 1 == pieces ? range.collisions - p * each : each;
      s.ids.first = pieces == 1 ? range.first_collision_id
                                : range.first_collision_id + static_cast<std::int64_t>(p * each);
      s.ids.last = pieces == 1 ? range.last_collision_id
                               : s.ids.first + static_cast<std::int64_t>(s.rows) - 1;
      slices.push_back(s);
    }
    total += range.collisions;
  }
  return slices;
}

// Where the values go: per view column, its array (nullptr: not read).
struct Targets {
  std::array<std::int64_t*, kView.size()> integers{};
  std::array<double*, kView.size()> reals{};
};

// The slice's rows decoded into their places.
void fill(Store& store, const Slice& slice, const Targets& out) {
  CollisionCursor cursor(store, slice.run, CollisionFields::all, slice.ids);
  StoredCollision row;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t r = slice.offset;
  const std::size_t end = slice.offset + slice.rows;
  auto changed = [&](const char* what) {
    throw StoreError(store.path(), "run " + std::to_string(slice.run) + " has " + what +
                                       " collisions with ids " + std::to_string(slice.ids.first) +
                                       " to " + std::to_string(slice.ids.last) +
                                       " than its collision range (" + std::to_string(slice.rows) +
                                       "): the store changed while it was read; read it again");
  };
  while (cursor.next(row)) {
    if (r == end) changed("more");
    auto integer = [&](std::size_t k, std::int64_t v) {
      if (out.integers[k] != nullptr) out.integers[k][r] = v;
    };
    auto real = [&](std::size_t k, double v) {
      if (out.reals[k] != nullptr) out.reals[k][r] = v;
    };
    integer(0, slice.run);
    integer(1, row.collision_id);
    integer(2, row.i);
    integer(3, row.j);
    integer(4, row.first_step);
    integer(5, row.last_step);
    integer(6, row.last_step - row.first_step + 1);
    real(7, row.pre.kx);
    real(8, row.pre.ky);
    real(9, row.pre.xi_n);
    real(10, row.pre.xi_t);
    // The post state exists only for a complete collision (NULL in the view otherwise).
    const bool post = row.complete;
    real(11, post ? row.post.kx : nan);
    real(12, post ? row.post.ky : nan);
    real(13, post ? row.post.xi_n : nan);
    real(14, post ? row.post.xi_t : nan);
    real(15, row.max_overlap);
    integer(16, row.interference);
    integer(17, row.complete ? 1 : 0);
    real(18, row.friction_work);
    real(19, row.normal_work);
    real(20, row.spring_energy);
    real(21, row.theta);
    integer(22, row.pre.xi_n > 0.0 ? 0 : 1);  // the view's theta_undefined
    real(23, roughness(row));
    ++r;
  }
  if (r != end) changed("fewer");
}

}  // namespace

ColumnTable read_collisions(Store& store, std::span<const std::int64_t> runs,
                            const CollisionReadOptions& options) {
  const std::vector<std::size_t> chosen = selected_columns(options.columns);
  const unsigned threads =
      options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  // Pieces of a few per thread balance runs of unequal length; one thread reads runs whole.
  std::size_t total = 0;
  const std::size_t piece = threads == 1             ? std::numeric_limits<std::size_t>::max()
                            : options.slice_rows > 0 ? options.slice_rows
                                                     : std::size_t{1} << 18;
  const std::vector<Slice> slices = slices_of(store, runs, piece, total);

  ColumnTable result;
  result.rows = total;
  Targets targets;
  result.columns.reserve(chosen.size());
  for (const std::size_t k : chosen) {
    ColumnData c;
    c.name = kView[k].name;
    c.kind = kView[k].kind;
    c.unit = kView[k].unit;
    result.columns.push_back(std::move(c));
  }
  for (std::size_t n = 0; n < chosen.size(); ++n) {
    ColumnData& c = result.columns[n];
    if (c.kind == ColumnKind::integer) {
      c.integers.resize(total);  // unwritten: each thread first touches its own rows
      targets.integers[chosen[n]] = c.integers.data();
    } else {
      c.reals.resize(total);
      targets.reals[chosen[n]] = c.reals.data();
    }
  }

  // Each thread takes the next slice until none is left; the first error stops them all.
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](Store* own) {
    try {
      std::optional<Store> opened;
      for (std::size_t s; !failed && (s = next++) < slices.size();) {
        if (own == nullptr && !opened) {
          StoreOptions read_only;
          read_only.read_only = true;
          read_only.create = false;
          opened.emplace(store.path(), read_only);
        }
        fill(own != nullptr ? *own : *opened, slices[s], targets);
      }
    } catch (...) {
      const std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  const std::size_t helpers =
      slices.size() > 1 ? std::min<std::size_t>(threads, slices.size()) - 1 : 0;
  std::vector<std::thread> pool;
  pool.reserve(helpers);
  try {
    for (std::size_t t = 0; t < helpers; ++t) pool.emplace_back(work, nullptr);
  } catch (const std::system_error&) {
    // No more threads to be had: those started and this one read every slice.
  }
  work(&store);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return result;
}

}  // namespace spinshear::schema
