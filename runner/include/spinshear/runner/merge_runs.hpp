#pragma once
// One campaign database from the runs of a campaign folder: every complete run of
// DIR/runs/<id>/run.sqlite, merged by schema::merge_store (idempotent by run_id).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "spinshear/runner/campaign_dir.hpp"

namespace spinshear::runner {

struct FolderMergeReport {
  std::filesystem::path database;
  std::uint64_t merged = 0;           ///< runs copied now
  std::uint64_t already_present = 0;  ///< runs the database held before
  std::uint64_t not_complete = 0;     ///< stores whose run is not complete (left out)
  std::uint64_t running = 0;          ///< runs a process holds (left out)
  std::uint64_t without_store = 0;    ///< run folders without a store (never started)
  std::vector<std::pair<std::string, std::string>> errors;  ///< (id, message) of stores that failed
  std::uint64_t runs_in_database = 0;  ///< complete runs the database holds afterwards
  std::uint64_t replaced = 0;          ///< runs that grew since their merge: copy replaced
  std::uint64_t superseded = 0;        ///< copies of older stores of redone runs, removed
  std::uint64_t pruned = 0;            ///< run stores removed (--prune)
  double pruned_bytes = 0;             ///< their size
};

/// How far a merge has come: run stores looked at, and their bytes (for a rate and an ETA).
struct MergeProgress {
  std::size_t stores_done = 0, stores = 0;
  double bytes_done = 0, bytes = 0;
  double seconds = 0;  ///< since the merge started
};

struct MergeRunsOptions {
  /// Remove the store of every run the database holds complete and up to date (same steps),
  /// that no process runs, leaving DIR/runs/<id>/pruned.txt, which names the database: status
  /// and run then take the run from there (complete; it can no longer grow).
  bool prune = false;
  /// Called after each run's store (merged, skipped or failed).
  std::function<void(const MergeProgress&)> on_progress;
};

/// A progress callback that prints "PREFIX: merged K/N run stores (X of Y), R/s, ETA T" on
/// stderr at most every `seconds` and once at the end, when the merge lasts that long.
std::function<void(const MergeProgress&)> merge_progress_on_stderr(std::string prefix,
                                                                   double seconds = 2.0);

/// Merges every complete run of `dir` into `database` (created when missing), in the order of
/// the run ids, under an exclusive lock on `<database>.lock` so that concurrent merges queue.
/// A store that cannot be merged is reported in `errors` and the others are merged anyway.
/// Throws schema::StoreError when the database itself cannot be opened or written.
FolderMergeReport merge_runs(const CampaignDir& dir, const std::filesystem::path& database,
                             const MergeRunsOptions& options = {});

}  // namespace spinshear::runner
