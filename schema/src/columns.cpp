// Tables of a store read into columns (columns.hpp).
#include "spinshear/schema/columns.hpp"

#include <sqlite3.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "spinshear/schema/collision_rows.hpp"

namespace spinshear::schema {

namespace {

ColumnKind kind_of_declared(const char* declared) {
  const std::string_view type = declared == nullptr ? "" : declared;
  if (type == "INTEGER") return ColumnKind::integer;
  if (type == "TEXT") return ColumnKind::text;
  return ColumnKind::real;
}

bool is_blob(const char* declared) {
  return declared != nullptr && std::string_view(declared) == "BLOB";
}

// A table name goes into SQL text: only a plain identifier (the store's own names are).
void check_identifier(std::string_view table) {
  const bool plain =
      !table.empty() && table.find_first_not_of(
                            "abcdefghijklmnopqrstuvwxyz"
                            "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") == std::string_view::npos;
  if (!plain) throw std::invalid_argument("'" + std::string(table) + "' is not a table name");
}

}  // namespace

const ColumnData* ColumnTable::find(std::string_view name) const {
  for (const auto& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

std::vector<std::int64_t> run_keys(Store& store) {
  std::vector<std::int64_t> keys;
  Statement s = store.prepare("SELECT run FROM runs ORDER BY run");
  while (s.step()) keys.push_back(s.column_int(0));
  return keys;
}

ColumnTable read_table(Store& store, std::string_view table, std::span<const std::int64_t> runs) {
  check_identifier(table);
  if (!store.has_table(table))
    throw std::invalid_argument(store.path().string() + ": the store has no table '" +
                                std::string(table) + "' (schema version " +
                                std::to_string(store.schema_version()) + ")");
  // The rows of one run by the table's key (run, ...): in key order without a sort. SQLite's
  // own calls, for the declared types and to read each value once.
  sqlite3_stmt* raw = nullptr;
  const std::string sql = "SELECT * FROM " + std::string(table) + " WHERE run = ?";
  if (const int rc = sqlite3_prepare_v2(store.handle(), sql.c_str(), -1, &raw, nullptr);
      rc != SQLITE_OK)
    store.fail(rc, "cannot read the table " + std::string(table));
  ColumnTable result;
  std::vector<int> source;  // the statement's column of each result column
  const int count = sqlite3_column_count(raw);
  for (int c = 0; c < count; ++c) {
    const char* declared = sqlite3_column_decltype(raw, c);
    if (is_blob(declared)) continue;  // checkpoints, snapshots: not columns of numbers
    ColumnData column;
    column.name = sqlite3_column_name(raw, c);
    column.kind = kind_of_declared(declared);
    result.columns.push_back(std::move(column));
    source.push_back(c);
  }
  for (const std::int64_t run : runs) {
    sqlite3_bind_int64(raw, 1, run);
    int rc = 0;
    while ((rc = sqlite3_step(raw)) == SQLITE_ROW) {
      for (std::size_t k = 0; k < source.size(); ++k) {
        ColumnData& column = result.columns[k];
        const int c = source[k];
        const bool null = sqlite3_column_type(raw, c) == SQLITE_NULL;
        switch (column.kind) {
          case ColumnKind::integer:
            column.integers.push_back(null ? 0 : sqlite3_column_int64(raw, c));
            column.missing.push_back(null ? 1 : 0);
            break;
          case ColumnKind::real:
            column.reals.push_back(null ? std::numeric_limits<double>::quiet_NaN()
                                        : sqlite3_column_double(raw, c));
            break;
          case ColumnKind::text: {
            const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(raw, c));
            column.texts.emplace_back(text == nullptr ? "" : text);
            column.missing.push_back(null ? 1 : 0);
            break;
          }
        }
      }
      ++result.rows;
    }
    if (rc != SQLITE_DONE) {
      sqlite3_finalize(raw);
      store.fail(rc, "cannot read the table " + std::string(table));
    }
    sqlite3_reset(raw);
  }
  sqlite3_finalize(raw);
  return result;
}

ColumnTable read_collisions(Store& store, std::span<const std::int64_t> runs) {
  std::uint64_t total = 0;
  for (const std::int64_t run : runs) total += collision_range(store, run).collisions;
  ColumnTable result;
  auto add = [&](std::string name, ColumnKind kind, std::string unit) {
    ColumnData c;
    c.name = std::move(name);
    c.kind = kind;
    c.unit = std::move(unit);
    if (kind == ColumnKind::integer)
      c.integers.reserve(total);
    else
      c.reals.reserve(total);
    result.columns.push_back(std::move(c));
  };
  auto integer = [&](std::string name) { add(std::move(name), ColumnKind::integer, "1"); };
  auto real = [&](std::string name, std::string unit) {
    add(std::move(name), ColumnKind::real, std::move(unit));
  };
  integer("run");
  integer("collision_id");
  integer("i");
  integer("j");
  integer("first_step");
  integer("last_step");
  integer("contact_steps");
  real("pre_kx", "1");
  real("pre_ky", "1");
  real("pre_xi_n", "a/t");
  real("pre_xi_t", "a/t");
  real("post_kx", "1");
  real("post_ky", "1");
  real("post_xi_n", "a/t");
  real("post_xi_t", "a/t");
  real("max_overlap", "a");
  integer("interference");
  integer("complete");
  real("friction_work", "m a^2/t^2");
  real("normal_work", "m a^2/t^2");
  real("spring_energy", "m a^2/t^2");
  real("theta", "rad");
  integer("theta_undefined");
  real("beta", "1");
  for (std::size_t k = 4; k <= 6; ++k) result.columns[k].unit = std::string("steps");
  auto& c = result.columns;
  StoredCollision row;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const std::int64_t run : runs) {
    CollisionCursor cursor(store, run, CollisionFields::all);
    while (cursor.next(row)) {
      const std::int64_t values[] = {run,
                                     row.collision_id,
                                     row.i,
                                     row.j,
                                     row.first_step,
                                     row.last_step,
                                     row.last_step - row.first_step + 1};
      for (std::size_t k = 0; k < 7; ++k) c[k].integers.push_back(values[k]);
      // The post state exists only for a complete collision (NULL in the view otherwise).
      const bool post = row.complete;
      const double reals[] = {row.pre.kx,
                              row.pre.ky,
                              row.pre.xi_n,
                              row.pre.xi_t,
                              post ? row.post.kx : nan,
                              post ? row.post.ky : nan,
                              post ? row.post.xi_n : nan,
                              post ? row.post.xi_t : nan,
                              row.max_overlap};
      for (std::size_t k = 0; k < 9; ++k) c[7 + k].reals.push_back(reals[k]);
      c[16].integers.push_back(row.interference);
      c[17].integers.push_back(row.complete ? 1 : 0);
      c[18].reals.push_back(row.friction_work);
      c[19].reals.push_back(row.normal_work);
      c[20].reals.push_back(row.spring_energy);
      c[21].reals.push_back(row.theta);
      c[22].integers.push_back(row.pre.xi_n > 0.0 ? 0 : 1);  // the view's theta_undefined
      c[23].reals.push_back(roughness(row));
      ++result.rows;
    }
  }
  for (auto& column : c)
    if (column.kind == ColumnKind::integer) column.missing.assign(result.rows, 0);
  return result;
}

}  // namespace spinshear::schema
