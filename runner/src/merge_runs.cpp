#include "spinshear/runner/merge_runs.hpp"

#include <algorithm>

#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

namespace fs = std::filesystem;

FolderMergeReport merge_runs(const CampaignDir& dir, const fs::path& database) {
  FolderMergeReport report;
  report.database = database;
  if (!fs::is_directory(dir.runs()))
    throw RunnerError(dir.root().string() +
                      " is not a campaign folder (it has no runs/ folder; "
                      "`spinshear run CAMPAIGN.toml --dir " +
                      dir.root().string() + "` makes one)");
  // A run's folder belongs to its run: a database there would be taken for (or replace) the
  // run's store.
  std::error_code same;
  const fs::path runs = fs::weakly_canonical(dir.runs(), same);
  const fs::path target = fs::weakly_canonical(fs::absolute(database), same);
  if (std::mismatch(runs.begin(), runs.end(), target.begin(), target.end()).first == runs.end())
    throw RunnerError("cannot merge into " + database.string() + ": it is inside the campaign's " +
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
  schema::Statement present = campaign.prepare("SELECT 1 FROM runs WHERE run_id = ?");
  for (const std::string& id : dir.run_ids()) {
    const fs::path store = dir.store(id);
    // A run folder is named by its run's id: a run the database holds needs no look at its
    // store (which stays untouched).
    present.bind(1, std::string_view(id));
    const bool known = present.step();
    present.reset();
    if (known) {
      ++report.already_present;
      continue;
    }
    if (!fs::exists(store)) {
      ++report.without_store;
      continue;
    }
    if (lock_holder(dir.lock_file(id))) {
      ++report.running;
      continue;
    }
    try {
      const schema::MergeReport merged = schema::merge_store(campaign, store);
      report.merged += merged.merged;
      report.already_present += merged.already_present;
      report.not_complete += merged.not_complete;
    } catch (const schema::StoreLockedError&) {
      ++report.running;  // a writer took the store between the look at its run lock and now
    } catch (const schema::StoreError& e) {
      report.errors.emplace_back(id, e.what());
    }
  }
  report.runs_in_database =
      static_cast<std::uint64_t>(schema::count_runs(campaign, schema::RunStatus::complete));
  return report;
}

}  // namespace spinshear::runner
