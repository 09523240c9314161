// The scripts behind docs/accuracy.md and docs/physics.md §13 (scripts/*.py) on a small real
// campaign: the comparison of a fast study with its references finds no deviation of a store
// from itself (a database or the campaign folder of its run stores) and a MISS where a
// quantity was doubled, and the contact statistics give
// one row per sheared run with the store's own g0.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::analysis {
namespace {

namespace fs = std::filesystem;
using test_support::TempDir;

class Scripts : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    std::vector<schema::RunSpec> specs;
    for (double tau_scaled : {0.0, 6.0})
      specs.push_back(test_support::tiny_spec(0.7, 0.3, 1e-2, tau_scaled));
    specs.push_back(test_support::tiny_spec(0.8, 0.3, 5e-3, 0.0, 1.0));
    campaign_ = new fs::path(dir_->path() / "campaign.sqlite");
    const std::vector<fs::path> stores =
        test_support::build_campaign(specs, dir_->path(), *campaign_);
    // The same runs as a campaign folder that was not merged (merge = false).
    for (std::size_t k = 0; k < stores.size(); ++k) {
      const fs::path run = dir_->path() / "folder" / "runs" / ("run-" + std::to_string(k));
      fs::create_directories(run);
      fs::copy_file(stores[k], run / "run.sqlite");
    }
  }
  static void TearDownTestSuite() {
    delete campaign_;
    delete dir_;
  }
  // Debian's interpreter (a pyenv python3 on PATH may lack what Debian installs).
  static std::string script(const std::string& name) {
    const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    return python + " '" + std::string(SPINSHEAR_SCRIPTS_DIR) + "/" + name + "'";
  }
  static TempDir* dir_;
  static fs::path* campaign_;
};
TempDir* Scripts::dir_ = nullptr;
fs::path* Scripts::campaign_ = nullptr;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_F(Scripts, AFastStudyComparedWithItselfDeviatesNowhereAndAMovedQuantityMisses) {
  const std::string db = "'" + campaign_->string() + "'";
  const auto same = test_support::run_shell(
      script("compare_fast_study.py") + " " + db + " " + db + " --confidence 1.5", dir_->path());
  ASSERT_EQ(same.exit_code, 0) << same.err << same.out;
  // Three states, six quantities each; σ̃_− without torque is zero within noise.
  const std::size_t oks = count(same.out, "% ok");
  EXPECT_GE(oks, 15u) << same.out;
  EXPECT_EQ(count(same.out, "+0.0 ± "), oks) << same.out;
  EXPECT_NE(same.out.find(std::to_string(oks) + " ok, 0 ok (ref noise), 0 MISS."),
            std::string::npos)
      << same.out;

  // A campaign folder of the same runs, without a merge, reads as the database does.
  const auto folder = test_support::run_shell(script("compare_fast_study.py") + " '" +
                                                  (dir_->path() / "folder").string() + "' " + db +
                                                  " --confidence 1.5",
                                              dir_->path());
  ASSERT_EQ(folder.exit_code, 0) << folder.err << folder.out;
  EXPECT_EQ(folder.out, same.out);

  // The same runs with σ_+ doubled in the reference: every σ̃_+ misses (far beyond any block
  // error of these short runs), nothing else does.
  const fs::path moved = dir_->path() / "moved.sqlite";
  fs::copy_file(*campaign_, moved, fs::copy_options::overwrite_existing);
  const auto update = test_support::run_shell(
      "sqlite3 '" + moved.string() +
          "' \"UPDATE summaries SET mean = 2 * mean WHERE observable = 'sigma_plus'\"",
      dir_->path());
  ASSERT_EQ(update.exit_code, 0) << update.err;
  const auto off = test_support::run_shell(
      script("compare_fast_study.py") + " " + db + " '" + moved.string() + "' --confidence 1.5",
      dir_->path());
  ASSERT_EQ(off.exit_code, 0) << off.err << off.out;
  EXPECT_EQ(count(off.out, "-50.0 ± "), 3u) << off.out;  // 1/2 − 1
  EXPECT_EQ(count(off.out, "% MISS"), 3u) << off.out;
}

TEST_F(Scripts, ContactStatisticsGiveARowPerShearedRunWithItsG0) {
  const auto r = test_support::run_shell(
      script("contact_statistics.py") + " '" + campaign_->string() + "'", dir_->path());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  std::size_t rows = 0;
  const std::regex row(R"(^\| 0\.[78] \| )");
  for (std::size_t begin = 0, end; begin < r.out.size(); begin = end + 1) {
    end = r.out.find('\n', begin);
    if (end == std::string::npos) end = r.out.size();
    if (std::regex_search(r.out.substr(begin, end - begin), row)) ++rows;
  }
  EXPECT_EQ(rows, 3u) << r.out;
  // The g0 of the ν = 0.8 run as the store has it, to the digits the table prints.
  const auto g0 = test_support::run_shell(
      "sqlite3 '" + campaign_->string() +
          "' \"SELECT printf('| %.1f ± ', s.mean) FROM summaries s JOIN runs r USING (run) WHERE "
          "s.observable = 'g0' AND r.nu_requested = 0.8\"",
      dir_->path());
  ASSERT_EQ(g0.exit_code, 0) << g0.err;
  std::string value = g0.out.substr(0, g0.out.find('\n'));
  ASSERT_FALSE(value.empty());
  EXPECT_NE(r.out.find(value), std::string::npos) << value << "\n" << r.out;
}

}  // namespace
}  // namespace spinshear::analysis
