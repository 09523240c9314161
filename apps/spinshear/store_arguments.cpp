#include "store_arguments.hpp"

#include <stdexcept>

#include "spinshear/runner/campaign_dir.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

std::vector<std::filesystem::path> store_files(const std::vector<std::string>& arguments) {
  std::vector<std::filesystem::path> files;
  for (const std::string& argument : arguments) {
    std::error_code ec;
    if (!std::filesystem::is_directory(argument, ec)) {
      files.emplace_back(argument);
      continue;
    }
    // A folder that is no campaign folder, or holds nothing to read, is a mistaken argument.
    std::vector<std::filesystem::path> held;
    try {
      held = runner::CampaignDir(argument).run_stores();
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
    if (held.empty())
      throw UsageError(argument +
                       ": the campaign folder holds no run store yet (runs/<id>/run.sqlite)");
    files.insert(files.end(), held.begin(), held.end());
  }
  return files;
}

}  // namespace spinshear::apps
