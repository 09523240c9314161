#include "spinshear/runner/merge_runs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

namespace {

// The run of a store as merge sees it: nullopt when it cannot be read.
struct StoreRun {
  std::string run_id;
  schema::RunStatus status = schema::RunStatus::running;
  std::int64_t steps = 0;
};
std::optional<StoreRun> read_store_run(const fs::path& store) {
  try {
    schema::Store s(store, {.read_only = true, .create = false});
    schema::Statement q = s.prepare("SELECT run_id, status, steps FROM runs");
    if (!q.step()) return std::nullopt;
    const std::string run_id = q.column_text(0);
    return StoreRun{run_id, schema::parse_run_status(q.column_text(1), store, run_id),
                    q.column_int(2)};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

FolderMergeReport merge_runs(const CampaignDir& dir, const fs::path& database,
                             const MergeRunsOptions& options) {
  FolderMergeReport report;
  report.database = database;
  if (!fs::is_directory(dir.runs()))
    throw TargetError(dir.root().string() +
                      " is not a campaign folder (it has no runs/ folder; "
                      "`spinshear run CAMPAIGN.toml --dir " +
                      dir.root().string() + "` makes one)");
  // A run's folder belongs to its run: a database there would be taken for (or replace) the
  // run's store.
  std::error_code same;
  const fs::path runs = fs::weakly_canonical(dir.runs(), same);
  const fs::path target = fs::weakly_canonical(fs::absolute(database), same);
  if (std::mismatch(runs.begin(), runs.end(), target.begin(), target.end()).first == runs.end())
    throw TargetError("cannot merge into " + database.string() + ": it is inside the campaign's " +
                      dir.runs().string() +
                      " folder, where each run keeps its own store; merge into a file of its "
                      "own (by default " +
                      dir.campaign_db().string() + ")");
  if (!database.parent_path().empty()) {
    std::error_code ec;
    fs::create_directories(database.parent_path(), ec);
  }
  const RunLock lock = RunLock::acquire(fs::path(database.string() + ".lock"));
  schema::Store campaign(database);
  schema::check_merge_target(campaign);
  schema::Statement present =
      campaign.prepare("SELECT steps FROM runs WHERE run_id = ? AND status = ?");
  auto merged_steps = [&present](const std::string& id) -> std::optional<std::int64_t> {
    present.bind(1, std::string_view(id)).bind(2, schema::to_string(schema::RunStatus::complete));
    std::optional<std::int64_t> steps;
    if (present.step()) steps = present.column_int(0);
    present.reset();
    return steps;
  };
  const fs::path database_path = fs::absolute(database);
  const std::vector<std::string> ids = dir.run_ids();
  MergeProgress progress;
  progress.stores = ids.size();
  std::vector<double> store_bytes(ids.size(), 0.0);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    std::error_code ec;
    const auto size = fs::file_size(dir.store(ids[k]), ec);
    store_bytes[k] = ec ? 0.0 : static_cast<double>(size);
    progress.bytes += store_bytes[k];
  }
  const auto started = std::chrono::steady_clock::now();
  auto merge_one = [&](const std::string& id) {
    const fs::path store = dir.store(id);
    const std::optional<std::int64_t> known = merged_steps(id);
    if (!fs::exists(store)) {
      ++(known ? report.already_present : report.without_store);  // pruned, or never started
      return;
    }
    if (lock_holder(dir.lock_file(id))) {
      ++report.running;
      return;
    }
    const std::optional<StoreRun> stored = read_store_run(store);
    // A run the database holds is looked at only for its steps: a run that grew is merged anew.
    if (known && stored && stored->steps == *known) {
      ++report.already_present;
    } else {
      try {
        const schema::MergeReport merged = schema::merge_store(campaign, store);
        report.merged += merged.merged;
        report.already_present += merged.already_present;
        report.not_complete += merged.not_complete;
        report.replaced += merged.replaced;
        report.superseded += merged.superseded;
      } catch (const schema::StoreLockedError&) {
        ++report.running;  // a writer took the store between the look at its run lock and now
        return;
      } catch (const schema::StoreError& e) {
        report.errors.emplace_back(id, e.what());
        return;
      }
    }
    // Only a complete run whose merged copy is up to date, under its lock, loses its store.
    if (!options.prune || !stored || stored->status != schema::RunStatus::complete ||
        stored->run_id != id)
      return;
    const std::optional<std::int64_t> now = merged_steps(id);
    if (!now || *now != stored->steps) return;
    const std::optional<RunLock> run_lock = RunLock::try_acquire(dir.lock_file(id));
    if (!run_lock) return;
    std::error_code ec;
    const double bytes = static_cast<double>(fs::file_size(store, ec));
    write_file_atomically(
        dir.pruned_file(id),
        "database " + dir.database_name(database_path) + "\nmerged and its store (" +
            std::to_string(static_cast<std::uint64_t>(bytes)) +
            " bytes) removed by `spinshear merge --prune` at " + schema::utc_now() +
            ": the run is complete in that database and can no longer grow "
            "(delete this folder to redo it)\n");
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(store.string() + suffix, ec);
    ++report.pruned;
    report.pruned_bytes += bytes;
  };
  for (std::size_t k = 0; k < ids.size(); ++k) {
    merge_one(ids[k]);
    progress.stores_done = k + 1;
    progress.bytes_done += store_bytes[k];
    progress.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (options.on_progress) options.on_progress(progress);
  }
  // The keys a function of the runs held, not of when each was merged (merge.hpp).
  if (report.merged + report.replaced + report.superseded > 0) schema::renumber_runs(campaign);
  report.runs_in_database =
      static_cast<std::uint64_t>(schema::count_runs(campaign, schema::RunStatus::complete));
  return report;
}

std::function<void(const MergeProgress&)> merge_progress_on_stderr(std::string prefix,
                                                                   double seconds) {
  auto last = std::make_shared<double>(0.0);
  return [prefix = std::move(prefix), seconds, last](const MergeProgress& p) {
    const bool end = p.stores_done == p.stores;
    if (p.seconds < seconds || (!end && p.seconds - *last < seconds)) return;
    *last = p.seconds;
    const double rate = p.bytes_done / std::max(p.seconds, 1e-9);
    std::string line = fmt::format("{}: merged {}/{} run stores ({} of {}), {}/s", prefix,
                                   p.stores_done, p.stores, schema::memory_text(p.bytes_done),
                                   schema::memory_text(p.bytes), schema::memory_text(rate));
    if (!end && rate > 0) line += ", ETA " + schema::duration_text((p.bytes - p.bytes_done) / rate);
    std::cerr << line << "\n";
  };
}

}  // namespace spinshear::runner
