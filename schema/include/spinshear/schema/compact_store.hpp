#pragma once
// Compacting a run store once its run has completed. Rows appended in key order leave about a
// tenth of each B-tree page free (SQLite splits an index page evenly among its siblings, and a
// WITHOUT ROWID table is one); a copy made by VACUUM INTO fills its pages, so a completed store
// shrinks by that tenth at the cost of one read and one write of the file (docs/schema.md, "How
// a collision is stored").
#include <cstdint>
#include <optional>
#include <string>

namespace spinshear::schema {

class Store;

struct CompactedStore {
  std::uint64_t bytes_before = 0;
  std::uint64_t bytes_after = 0;
  double seconds = 0;
};

struct CompactOutcome {
  std::optional<CompactedStore> compacted;
  std::string skipped;  ///< why not, when compacted is empty
};
/// Replaces the file of `store`, which this process writes, by a compacted copy of it: the same
/// rows in full pages, written beside it, flushed to disk and renamed over it. The connection
/// stays open on the old file and must not write again. The store is left as it was, and the
/// reason returned, when it holds more than one run (a user's shared store: its other runs are
/// not ours to rewrite), when another connection has it open (it cannot leave WAL mode then), or
/// when the copy cannot be written (a full disk: the partial copy is removed).
CompactOutcome compact_run_store(Store& store);

}  // namespace spinshear::schema
