// The files of a campaign folder (issue 24, items 6 and 9): spinshear writes them itself and never
// through a symbolic link (a link in place of a run's lock or log truncated or appended to the
// file it pointed at), a write that meets a full disk leaves no temporary file behind, and merge
// reads the stores of an archive (a folder it may not write) into a database it may write.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

namespace fs = std::filesystem;
using namespace test_support;

const std::string kVictim = "a file the user keeps\n";

// A campaign of one quick run whose folder is prepared, and a file outside it.
struct LinkedCampaign {
  explicit LinkedCampaign(const TempDir& tmp)
      : file(write_campaign(tmp, "linked", 0.5, nu_grid("0.5"))),
        campaign(load_campaign(file)),
        dir(tmp / "linked.runs"),
        victim(tmp / "victim.txt") {
    dir.create();
    dir.prepare_run(campaign.runs.front());
    write_text(victim, kVictim);
  }
  std::string id() const { return campaign.runs.front().id(); }
  fs::path file;
  Campaign campaign;
  CampaignDir dir;
  fs::path victim;
};

TEST(CampaignFiles, ALinkInPlaceOfARunsLockIsRefusedAndItsTargetKeptWhole) {
  TempDir tmp;
  LinkedCampaign c(tmp);
  fs::create_symlink(c.victim, c.dir.lock_file(c.id()));
  const ProcessResult r = spinshear("run-one " + c.file.string() + " --index 0", tmp.path());
  EXPECT_NE(r.exit_code, 0) << r.all();
  EXPECT_TRUE(contains(r.err, c.dir.lock_file(c.id()).string() + " is a symbolic link")) << r.err;
  EXPECT_EQ(read_text(c.victim), kVictim);  // it was truncated to 0 bytes
  EXPECT_FALSE(fs::exists(c.dir.store(c.id())));
  // The lock file is also never opened through a link to read who holds it.
  EXPECT_FALSE(lock_holder_info(c.dir.lock_file(c.id())).has_value());
}

TEST(CampaignFiles, ALinkInPlaceOfARunsLogIsRefusedAndItsTargetNotAppendedTo) {
  TempDir tmp;
  LinkedCampaign c(tmp);
  fs::create_symlink(c.victim, c.dir.log_file(c.id()));
  const ProcessResult r = spinshear("run " + c.file.string() + " --quiet --jobs 1", tmp.path());
  EXPECT_NE(r.exit_code, 0) << r.all();
  EXPECT_TRUE(contains(r.all(), c.dir.log_file(c.id()).string() + " is a symbolic link"))
      << r.all();
  EXPECT_EQ(read_text(c.victim), kVictim);  // a line was appended to it
  EXPECT_TRUE(fs::is_symlink(c.dir.log_file(c.id())));
  // open_campaign_file refuses it by name, and opens a plain file.
  EXPECT_THROW(open_campaign_file(c.dir.log_file(c.id()), O_WRONLY | O_APPEND), RunnerError);
  const int fd = open_campaign_file(tmp / "plain.txt", O_WRONLY | O_CREAT | O_APPEND);
  EXPECT_GE(fd, 0);
  ::close(fd);
}

TEST(CampaignFiles, AWriteReplacesALinkInItsPlaceAndNeverWritesWhereItPoints) {
  TempDir tmp;
  LinkedCampaign c(tmp);
  const fs::path failed = c.dir.failure_file(c.id());
  fs::create_symlink(c.victim, failed);
  write_file_atomically(failed, "the run failed\n");
  EXPECT_FALSE(fs::is_symlink(failed));
  EXPECT_EQ(read_text(failed), "the run failed\n");
  EXPECT_EQ(read_text(c.victim), kVictim);
}

// A disk-full failure left `.failed.txt.tmpNNNN` files and no failed.txt: now the file is
// left as it was and no temporary file stays (a file-size limit stands in for a full disk).
TEST(CampaignFiles, AFullDiskLeavesTheOldFileAndNoTemporaryFile) {
  TempDir tmp;
  const fs::path file = tmp / "failed.txt";
  write_text(file, "the old text\n");
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto previous = ::signal(SIGXFSZ, SIG_IGN);  // a write beyond the limit fails (EFBIG)
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_file_atomically(file, std::string(100000, 'x'));
  } catch (const RunnerError& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, previous);
  EXPECT_TRUE(contains(message, "cannot write " + file.string())) << message;
  EXPECT_TRUE(contains(message, "the disk or the quota is full")) << message;
  EXPECT_EQ(read_text(file), "the old text\n");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(tmp.path()))
    names.push_back(entry.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"failed.txt"});
}

// `merge` from a read-only archive into a writable --out failed for every run.
TEST(CampaignFiles, MergeReadsTheStoresOfAnArchiveItMayNotWrite) {
  TempDir tmp;
  const fs::path file = write_campaign(tmp, "archive", 0.5, nu_grid("[0.5, 0.6]"));
  const ProcessResult ran = spinshear("run " + file.string() + " --quiet --jobs 2", tmp.path());
  ASSERT_EQ(ran.exit_code, 0) << ran.all();
  const fs::path folder = tmp / "archive.runs";
  fs::remove(folder / "campaign.sqlite");
  const auto read_only = fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                         fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    fs::permissions(entry.path(),
                    entry.is_directory()
                        ? read_only
                        : fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(folder, read_only);
  const fs::path out = tmp / "out";
  fs::create_directory(out);
  fs::permissions(out, fs::perms::all);
  ProcessOptions unprivileged;
  unprivileged.drop_privileges = true;  // root writes anywhere: merge as an ordinary user
  const ProcessResult merged = run_spinshear(
      {"merge", folder.string(), "--out", (out / "all.sqlite").string()}, tmp.path(), unprivileged);
  EXPECT_EQ(merged.exit_code, 0) << merged.all();
  EXPECT_TRUE(contains(merged.out, "merged 2 runs")) << merged.all();
}

}  // namespace
}  // namespace spinshear::runner
