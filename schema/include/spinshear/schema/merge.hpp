#pragma once
// Merging run stores into one campaign database for SQL users (architecture.md: one file per run
// while running, `merge` builds one database). A run's rows get a new `run` key in the
// campaign; its run_id stays its identity, so merging the same file twice adds nothing.
#include <cstdint>
#include <filesystem>
#include <string>

#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

struct MergeReport {
  std::uint64_t merged = 0;           ///< runs copied into the campaign
  std::uint64_t already_present = 0;  ///< runs whose run_id the campaign already holds
  std::uint64_t not_complete = 0;     ///< runs left out because they are not complete
  std::uint64_t replaced = 0;  ///< runs that grew since they were merged: their copy is replaced
  /// Copies of the same runs made by an older spinshear over another window (identity
  /// version 1), removed: the run was redone because such a store cannot grow.
  std::uint64_t superseded = 0;
};

/// Gives the runs of a campaign database the keys 1, 2, ... in the order of their run_id, and
/// the collisions the ids 1, 2, ... in the order (run, the engine's order within the run), when
/// they do not have them yet, in one transaction. The keys are then a function of the runs the
/// database holds, not of when each was merged: two merges of the same campaign, in any order or
/// in any number of steps, give the same database. Returns whether anything was renumbered.
bool renumber_runs(Store& campaign);

/// Deletes the run `run_id` and all its rows from a campaign database (nothing when absent).
void remove_run(Store& campaign, const std::string& run_id);

/// Refuses (StoreError) a merge target that is not a campaign database: one that holds a run
/// that is not complete (or a checkpoint), or runs without the campaign's indexes, which only
/// a run's own store lacks. Merging into it would turn a run's store into one its run can no
/// longer resume.
void check_merge_target(Store& campaign);

/// A run the campaign holds already is skipped, unless it grew since (its store has more
/// steps): then its copy is replaced.
/// Copies every complete run of the store at `run_file` (with its summaries, results, samples,
/// collisions, g(r), profiles and snapshots) into `campaign`, in one transaction. The run file
/// is opened like any store first (so an older one is migrated, a foreign one refused); the
/// campaign passes check_merge_target. Throws StoreError naming the file that fails.
MergeReport merge_store(Store& campaign, const std::filesystem::path& run_file);

}  // namespace spinshear::schema
