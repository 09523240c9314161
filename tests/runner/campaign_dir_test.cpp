// The campaign folder's parts without running anything: its paths, the run lock, the targets
// of status and merge, the Slurm scripts, and the small helpers of the backends.
#include "spinshear/runner/campaign_dir.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "spinshear/runner/run_one.hpp"
#include "spinshear/runner/slurm_backend.hpp"
#include "spinshear/runner/subprocess.hpp"
#include "spinshear/schema/numbers.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using test_support::contains;
using test_support::TempDir;

const char* kTwoRuns =
    "[campaign]\nname = \"pair\"\nseed = 2\n[scene]\nbox = 16.0\nwarmup_strain = 0.5\n"
    "measure_strain = 1.0\n[grid]\nnu = [0.5, 0.7]\nmu = 0.3\ngamma_dot = 1e-2\n";

TEST(CampaignDir, DefaultFolderIsBesideTheFileAndIgnoresTheCampaignName) {
  EXPECT_EQ(default_dir("campaigns/demo.toml"), std::filesystem::path("campaigns/demo.runs"));
  EXPECT_EQ(default_dir("/a/b/study"), std::filesystem::path("/a/b/study.runs"));
  const CampaignDir dir("/x/demo.runs");
  EXPECT_EQ(dir.store("0123456789abcdef"),
            std::filesystem::path("/x/demo.runs/runs/0123456789abcdef/run.sqlite"));
  EXPECT_EQ(dir.campaign_db(), std::filesystem::path("/x/demo.runs/campaign.sqlite"));
}

TEST(CampaignDir, PreparesARunFolderWithItsCanonicalParameters) {
  TempDir tmp;
  const Campaign c = parse_campaign(kTwoRuns, "pair.toml");
  const CampaignDir dir(tmp / "pair.runs");
  dir.create();
  dir.prepare_run(c.runs[0]);
  EXPECT_EQ(test_support::read_text(dir.spec_file(c.runs[0].id())), c.runs[0].spec.canonical());
  EXPECT_TRUE(contains(test_support::read_text(dir.root() / "README.txt"), "runs/<id>/spec.txt"));
  EXPECT_EQ(dir.run_ids(), std::vector<std::string>{c.runs[0].id()});
  const RunStatus status = inspect_run(dir, c.runs[0]);
  EXPECT_EQ(status.state, RunState::never_started);
  EXPECT_EQ(status.reason(), "never started");
  EXPECT_EQ(status.total_steps, c.runs[0].steps());
}

TEST(RunLock, IsExclusiveAcrossDescriptorsAndProcessesAndReleasedByDeath) {
  TempDir tmp;
  const auto file = tmp / "lock";
  auto first = RunLock::try_acquire(file);
  ASSERT_TRUE(first.has_value());
  EXPECT_FALSE(RunLock::try_acquire(file).has_value());  // another descriptor, same process
  first->describe_holder();
  const auto holder = lock_holder(file);
  ASSERT_TRUE(holder.has_value());
  EXPECT_TRUE(contains(*holder, "pid " + std::to_string(getpid()) + " on ")) << *holder;
  first.reset();
  EXPECT_FALSE(lock_holder(file).has_value());

  // A child that takes the lock and dies by SIGKILL leaves it free.
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  if (child == 0) {
    auto lock = RunLock::try_acquire(file);
    const char byte = lock ? 'y' : 'n';
    [[maybe_unused]] auto n = write(ready[1], &byte, 1);
    pause();
    _exit(0);
  }
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  EXPECT_EQ(byte, 'y');
  EXPECT_TRUE(lock_holder(file).has_value());
  EXPECT_FALSE(RunLock::try_acquire(file).has_value());
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  EXPECT_FALSE(lock_holder(file).has_value());
  EXPECT_TRUE(RunLock::try_acquire(file).has_value());
  close(ready[0]);
  close(ready[1]);
  EXPECT_FALSE(lock_holder(tmp / "no-such-lock").has_value());
}

TEST(ResolveTarget, TakesAFolderOrACampaignFile) {
  TempDir tmp;
  const auto file = tmp / "pair.toml";
  test_support::write_text(file, kTwoRuns);
  const Target from_file = resolve_target(file);
  EXPECT_EQ(from_file.dir.root(), tmp / "pair.runs");
  EXPECT_EQ(from_file.campaign_file, file);
  EXPECT_EQ(resolve_target(file, tmp / "other").dir.root(), tmp / "other");
  const CampaignDir dir(tmp / "pair.runs");
  dir.create();
  EXPECT_FALSE(resolve_target(dir.root()).campaign_file.has_value());
  dir.remember_campaign(file);
  EXPECT_EQ(resolve_target(dir.root()).campaign_file, dir.campaign_copy());
  EXPECT_THROW(resolve_target(dir.root(), tmp / "x"), RunnerError);
  try {
    resolve_target(tmp / "missing");
    ADD_FAILURE() << "no error";
  } catch (const RunnerError& e) {
    EXPECT_TRUE(contains(e.what(), "missing does not exist")) << e.what();
  }
}

TEST(FindRun, ByIdAndByIndexWithMessagesThatSayWhatThereIs) {
  const Campaign c = parse_campaign(kTwoRuns, "pair.toml");
  EXPECT_EQ(&find_run(c, c.runs[1].id()), &c.runs[1]);
  EXPECT_EQ(&find_run(c, std::size_t{0}), &c.runs[0]);
  try {
    find_run(c, std::size_t{2});
    ADD_FAILURE() << "no error";
  } catch (const RunnerError& e) {
    EXPECT_TRUE(contains(e.what(), "pair.toml has 2 runs, numbered 0 to 1")) << e.what();
  }
  EXPECT_EQ(describe(c.runs[0]),
            "nu = 0.5, mu = 0.3, gamma_dot = 0.01, tau = 0, L = 16, replica 0");
}

TEST(SlurmScripts, OneArrayTaskPerRunWithThrottleAndPassedThroughOptions) {
  TempDir tmp;
  const Campaign c = parse_campaign(kTwoRuns, "pair.toml");
  const CampaignDir dir(tmp / "pair.runs");
  SlurmOptions options;
  options.max_parallel = 0;
  options.executable = "/opt/spinshear/bin/spinshear";
  options.sbatch_args = {"--account=granular"};
  const std::vector<std::string> ids = {c.runs[1].id(), c.runs[0].id()};
  const auto s = slurm_scripts(c, dir, ids, options, next_submission_folder(dir));
  EXPECT_EQ(s.folder, tmp / "pair.runs" / "slurm" / "1");
  EXPECT_TRUE(contains(s.array_script, "#SBATCH --array=0-1\n")) << s.array_script;
  EXPECT_TRUE(contains(s.array_script, "#SBATCH --account=granular\n")) << s.array_script;
  EXPECT_TRUE(contains(s.array_script, "#SBATCH --job-name=spinshear-pair\n")) << s.array_script;
  EXPECT_TRUE(contains(s.array_script, "runs=(\n  " + ids[0] + "\n  " + ids[1] + "\n)"))
      << s.array_script;
  EXPECT_TRUE(contains(s.array_script, "exec /opt/spinshear/bin/spinshear run-one "))
      << s.array_script;
  EXPECT_TRUE(contains(s.merge_script, "exec /opt/spinshear/bin/spinshear merge " +
                                           std::filesystem::absolute(dir.root()).string()))
      << s.merge_script;
  EXPECT_TRUE(contains(s.merge_script, "#SBATCH --account=granular\n")) << s.merge_script;
  options.max_parallel = 8;
  EXPECT_TRUE(contains(slurm_scripts(c, dir, ids, options, dir.slurm() / "1").array_script,
                       "#SBATCH --array=0-1%8\n"));
  EXPECT_THROW(slurm_scripts(c, dir, {}, options, dir.slurm() / "1"), RunnerError);
  // No submission yet: the scheduler has nothing to say, and says nothing.
  const SchedulerView view = scheduler_view(dir);
  EXPECT_FALSE(view.any_submission);
  EXPECT_TRUE(view.tasks.empty());
}

TEST(Subprocess, CommandsTheirOutputAndHowTheyEnded) {
  const CommandResult r = run_command({"sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  try {
    run_command({"spinshear-no-such-command"}, "install it");
    ADD_FAILURE() << "no error";
  } catch (const RunnerError& e) {
    EXPECT_TRUE(contains(e.what(), "cannot run spinshear-no-such-command")) << e.what();
    EXPECT_TRUE(contains(e.what(), "install it")) << e.what();
  }
  EXPECT_EQ(describe_wait_status(3 << 8), "exited with status 3");
  EXPECT_TRUE(contains(describe_wait_status(SIGKILL), "killed by signal 9"))
      << describe_wait_status(SIGKILL);
  EXPECT_EQ(shell_quote("plain/path-1.toml"), "plain/path-1.toml");
  EXPECT_EQ(shell_quote("it's here"), "'it'\\''s here'");
  EXPECT_EQ(schema::duration_text(12.34), "12.3 s");
  EXPECT_EQ(schema::duration_text(600), "10.0 min");
  EXPECT_GE(available_cpus(), 1u);
}

}  // namespace
}  // namespace spinshear::runner
