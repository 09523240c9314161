#pragma once
// Compacting a run store once its run has completed. Since schema version 12 its collision rows
// fill their pages as they are appended (a rowid table keyed in engine order), so a copy made by
// VACUUM INTO gains only the store's free pages: those a migration from an older layout leaves
// (about half the file), or a window discarded and run again. A store with fewer than a twentieth
// of its pages free is left as it is, at no cost (docs/schema.md, "How a collision is stored").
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
  std::string skipped;  ///< why not, when compacted is empty; empty when nothing was to gain
};
/// Replaces the file of `store`, which this process writes, by a compacted copy of it: the same
/// rows in full pages, written beside it, flushed to disk and renamed over it. The connection
/// stays open on the old file and must not write again. The store is left as it was, and the
/// reason returned, when fewer than a twentieth of its pages are free (no reason: nothing to gain),
/// when it holds more than one run (a user's shared store: its other runs are
/// not ours to rewrite), when another connection has it open (it cannot leave WAL mode then), or
/// when the copy cannot be written (a full disk: the partial copy is removed).
CompactOutcome compact_run_store(Store& store);

}  // namespace spinshear::schema
