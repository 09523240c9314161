// Tables of a store read into columns (columns.hpp).
#include "spinshear/schema/columns.hpp"

#include <sqlite3.h>
#include <sys/mman.h>

#include <cstdlib>
#include <limits>
#include <new>
#include <stdexcept>
#include <utility>

namespace spinshear::schema {

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

}  // namespace

void* allocate_column(std::size_t bytes) {
  if (bytes < 2 * kHugePage) return ::operator new(bytes);
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (p == nullptr) throw std::bad_alloc();
  madvise(p, rounded, MADV_HUGEPAGE);  // a hint: without huge pages the column works the same
  return p;
}

void free_column(void* p, std::size_t bytes) noexcept {
  if (bytes < 2 * kHugePage)
    ::operator delete(p);
  else
    std::free(p);
}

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

}  // namespace spinshear::schema
