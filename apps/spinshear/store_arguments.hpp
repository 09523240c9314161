#pragma once
// The stores a reading command (tables, fit, report cost, export) is given: files (run stores or
// campaign databases) as they are, and campaign folders as the run stores they hold
// (runner::CampaignDir::run_stores), so that a study read by spinshear alone never merges.
#include <filesystem>
#include <string>
#include <vector>

namespace spinshear::apps {

/// `arguments` with each campaign folder replaced by its stores. Throws std::runtime_error naming
/// a folder that is not a campaign folder or holds no store.
std::vector<std::filesystem::path> store_files(const std::vector<std::string>& arguments);

}  // namespace spinshear::apps
