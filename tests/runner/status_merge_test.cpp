// spinshear status and merge end to end, and the messages of the campaign commands, with small
// real campaigns: what status says about every state, merges that take every complete run once,
// and the scripts of a Slurm dry run.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/local_backend.hpp"
#include "spinshear/runner/merge_runs.hpp"
#include "spinshear/runner/run_one.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using namespace test_support;

TEST(MergeRuns, ReportsProgressPerStoreAndPrintsItWhenItLasts) {
  TempDir tmp;
  const fs::path file = write_campaign(tmp, "progress", 1.0, nu_grid("[0.5, 0.6]"));
  const Campaign campaign = load_campaign(file);
  const CampaignDir dir(tmp / "progress.runs");
  dir.create();
  for (const PlannedRun& run : campaign.runs)
    ASSERT_EQ(run_one(dir, run, {}).outcome, RunOneOutcome::completed);
  std::vector<MergeProgress> seen;
  const FolderMergeReport merged = merge_runs(
      dir, dir.campaign_db(), {.on_progress = [&](const MergeProgress& p) { seen.push_back(p); }});
  EXPECT_EQ(merged.merged, 2u);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].stores_done, 1u);
  EXPECT_EQ(seen[1].stores_done, 2u);
  EXPECT_EQ(seen[1].stores, 2u);
  EXPECT_GT(seen[0].bytes_done, 0.0);
  EXPECT_LT(seen[0].bytes_done, seen[1].bytes_done);
  EXPECT_DOUBLE_EQ(seen[1].bytes_done, seen[1].bytes);

  const auto print = merge_progress_on_stderr("spinshear merge", 2.0);
  auto printed = [&](std::size_t done, double seconds) {
    ::testing::internal::CaptureStderr();
    print({.stores_done = done,
           .stores = 4,
           .bytes_done = 1e9 * static_cast<double>(done),
           .bytes = 4e9,
           .seconds = seconds});
    return ::testing::internal::GetCapturedStderr();
  };
  EXPECT_EQ(printed(1, 0.5), "");  // a short merge says nothing
  const std::string line = printed(2, 4.0);
  EXPECT_TRUE(contains(line, "spinshear merge: merged 2/4 run stores")) << line;
  EXPECT_TRUE(contains(line, "ETA")) << line;
  EXPECT_EQ(printed(3, 5.0), "");            // at most every 2 s
  const std::string last = printed(4, 5.5);  // and always at the end
  EXPECT_TRUE(contains(last, "merged 4/4")) << last;
  EXPECT_FALSE(contains(last, "ETA")) << last;
}

TEST(StatusCommand, SaysWhyEveryRunIsPending) {
  TempDir tmp;
  const fs::path file = write_campaign(tmp, "states", 2.0, nu_grid("[0.4, 0.5, 0.6, 0.7]"));
  const Campaign campaign = load_campaign(file);
  ASSERT_EQ(campaign.runs.size(), 4u);
  const CampaignDir dir(tmp / "states.runs");
  dir.create();
  const std::string never = campaign.runs[0].id(), interrupted = campaign.runs[1].id(),
                    running = campaign.runs[2].id(), done = campaign.runs[3].id();
  // Interrupted: stopped at the first sample boundary, with a checkpoint.
  runner::ExecuteOptions stop_at_once;
  stop_at_once.stop_requested = [] { return true; };
  const RunOneResult stopped = run_one(dir, campaign.runs[1], stop_at_once);
  ASSERT_EQ(stopped.outcome, RunOneOutcome::interrupted) << stopped.message;
  // Complete: by run-one, by index.
  const test_support::ProcessResult one =
      spinshear("run-one " + file.string() + " --index 3", tmp.path());
  ASSERT_EQ(one.exit_code, 0) << one.all();
  // Running: this process holds the run's lock.
  dir.prepare_run(campaign.runs[2]);
  auto lock = RunLock::try_acquire(dir.lock_file(running));
  ASSERT_TRUE(lock.has_value());
  lock->describe_holder(1234);  // as run-one does, about once a second

  const auto status = runs_by_id(status_json(file, tmp.path()));
  EXPECT_EQ(status.at(never)["state"], "pending");
  EXPECT_EQ(status.at(never)["reason"], "never started");
  EXPECT_EQ(status.at(interrupted)["state"], "pending");
  EXPECT_EQ(status.at(interrupted)["reason"],
            "interrupted at step " + std::to_string(stopped.run.steps) + " of " +
                std::to_string(campaign.runs[1].steps()) + "; resumes from its checkpoint");
  EXPECT_EQ(status.at(running)["state"], "running");
  EXPECT_EQ(status.at(running)["steps"], 1234);
  EXPECT_EQ(status.at(running)["steps_live"], true);
  EXPECT_TRUE(contains(status.at(running)["reason"].get<std::string>(),
                       "running: pid " + std::to_string(getpid()) + " on "))
      << status.at(running);
  EXPECT_EQ(status.at(done)["state"], "done");
  EXPECT_EQ(status.at(done)["steps"], campaign.runs[3].steps());
  EXPECT_EQ(status.at(done)["sessions"], 1);
  EXPECT_GT(status.at(done)["wall_seconds"].get<double>(), 0.0);

  const test_support::ProcessResult text = spinshear("status " + file.string(), tmp.path());
  EXPECT_EQ(text.exit_code, 0) << text.all();
  EXPECT_TRUE(contains(text.out, "campaign states")) << text.out;
  EXPECT_TRUE(contains(text.out, "never started")) << text.out;
  EXPECT_TRUE(contains(
      text.out, "4 runs: 1 done, 1 running, 0 failed, 2 pending (1 interrupted, 1 never started)"))
      << text.out;

  // A run another process holds is not run: run-one says who holds it.
  const test_support::ProcessResult locked =
      spinshear("run-one " + file.string() + " --run " + running, tmp.path());
  EXPECT_EQ(locked.exit_code, 75) << locked.all();
  EXPECT_TRUE(contains(locked.err, "is being run by pid " + std::to_string(getpid())))
      << locked.err;
  EXPECT_FALSE(fs::exists(dir.store(running)));
}

// A campaign whose runs differ in L (a box chosen per density, as in paper-2011) shows L, so that
// two rows of one (ν, μ, γ̇, τ̃) are told apart; one box for all shows none.
TEST(StatusCommand, ShowsTheBoxWhenTheRunsDifferInIt) {
  TempDir tmp;
  const fs::path file = write_campaign(
      tmp, "boxes", 2.0,
      nu_grid("[0.4, 0.5]") + "\n[[override]]\nwhere = { nu = 0.5 }\nset = { box = 24 }\n");
  const test_support::ProcessResult status = spinshear("status " + file.string(), tmp.path());
  ASSERT_EQ(status.exit_code, 0) << status.all();
  EXPECT_TRUE(contains(status.out, " L ")) << status.out;
  EXPECT_TRUE(contains(status.out, " 24 ")) << status.out;
  const fs::path one = write_campaign(tmp, "one", 2.0, nu_grid("[0.4, 0.5]"));
  const test_support::ProcessResult plain = spinshear("status " + one.string(), tmp.path());
  ASSERT_EQ(plain.exit_code, 0) << plain.all();
  EXPECT_FALSE(contains(plain.out, " L ")) << plain.out;
}

TEST(MergeCommand, MergesEveryCompleteRunOnceWhereverAsked) {
  TempDir tmp;
  const fs::path file = write_campaign(tmp, "merged", 1.0, nu_grid("[0.5, 0.6, 0.7]"));
  const Campaign campaign = load_campaign(file);
  const CampaignDir dir(tmp / "merged.runs");
  for (std::size_t k = 0; k < 2; ++k) {
    const test_support::ProcessResult one =
        spinshear("run-one " + file.string() + " --index " + std::to_string(k), tmp.path());
    ASSERT_EQ(one.exit_code, 0) << one.all();
  }
  const fs::path out = tmp / "elsewhere" / "all.sqlite";
  const test_support::ProcessResult first =
      spinshear("merge " + dir.root().string() + " --out " + out.string(), tmp.path());
  ASSERT_EQ(first.exit_code, 0) << first.all();
  EXPECT_TRUE(contains(first.out, "merged 2 runs")) << first.out;
  const auto collisions = table_rows(out, "collisions");
  const auto samples = table_rows(out, "samples");
  EXPECT_FALSE(collisions.empty());
  // Again: nothing new. Then the third run, merged through the campaign file's default folder.
  const test_support::ProcessResult again =
      spinshear("merge " + dir.root().string() + " --out " + out.string(), tmp.path());
  EXPECT_EQ(again.exit_code, 0) << again.all();
  EXPECT_TRUE(contains(again.out, "merged 0 runs")) << again.out;
  EXPECT_TRUE(contains(again.out, "2 there already")) << again.out;
  EXPECT_EQ(table_rows(out, "collisions"), collisions);
  EXPECT_EQ(table_rows(out, "samples"), samples);
  ASSERT_EQ(spinshear("run-one " + file.string() + " --run " + campaign.runs[2].id(), tmp.path())
                .exit_code,
            0);
  const test_support::ProcessResult third =
      spinshear("merge " + file.string() + " --out " + out.string(), tmp.path());
  EXPECT_TRUE(contains(third.out, "merged 1 run into")) << third.out;
  EXPECT_TRUE(contains(third.out, "it holds 3 complete runs")) << third.out;
  // The one run's rows are those of its own store.
  EXPECT_EQ(table_rows(dir.store(campaign.runs[2].id()), "collisions").size() + collisions.size(),
            table_rows(out, "collisions").size());
}

TEST(CampaignCommands, ErrorsNameTheProblemAndExitNonZero) {
  TempDir tmp;
  const fs::path file = tmp / "broken.toml";
  write_text(
      file,
      "[campaign]\nseed = 1\n[scene]\nboxx = 30\n[grid]\nnu = 0.5\nmu = 0.3\ngamma_dot = 1e-2\n");
  const test_support::ProcessResult broken = spinshear("run " + file.string(), tmp.path());
  EXPECT_EQ(broken.exit_code, 2);
  EXPECT_TRUE(contains(broken.err, "broken.toml:4: scene.boxx: unknown key")) << broken.err;
  EXPECT_TRUE(contains(broken.err, "nothing run")) << broken.err;
  EXPECT_FALSE(fs::exists(tmp / "broken.runs"));

  const fs::path good = write_campaign(tmp, "good", 1.0, nu_grid("0.5"));
  const test_support::ProcessResult unknown =
      spinshear("run-one " + good.string() + " --run 0123456789abcdef", tmp.path());
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(contains(unknown.err, "has no run 0123456789abcdef")) << unknown.err;
  EXPECT_TRUE(contains(unknown.err, "spinshear plan")) << unknown.err;
  const test_support::ProcessResult index =
      spinshear("run-one " + good.string() + " --index 7", tmp.path());
  EXPECT_EQ(index.exit_code, 2);
  EXPECT_TRUE(contains(index.err, "has 1 runs, numbered 0 to 0")) << index.err;
  const test_support::ProcessResult neither = spinshear("run-one " + good.string(), tmp.path());
  EXPECT_NE(neither.exit_code, 0);
  EXPECT_TRUE(contains(neither.all(), "--run ID or --index K")) << neither.all();

  const test_support::ProcessResult missing =
      spinshear("status " + (tmp / "nowhere").string(), tmp.path());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(contains(missing.err, "does not exist: give a campaign file")) << missing.err;
  const test_support::ProcessResult not_folder =
      spinshear("merge " + tmp.path().string(), tmp.path());
  EXPECT_EQ(not_folder.exit_code, 2);
  EXPECT_TRUE(contains(not_folder.err, "is not a campaign folder")) << not_folder.err;
  const test_support::ProcessResult jobs =
      spinshear("run " + good.string() + " --backend slurm --jobs 2", tmp.path());
  EXPECT_NE(jobs.exit_code, 0);
  EXPECT_TRUE(contains(jobs.all(), "--max-parallel")) << jobs.all();
  const test_support::ProcessResult backend =
      spinshear("run " + good.string() + " --backend pbs", tmp.path());
  EXPECT_NE(backend.exit_code, 0);
  EXPECT_TRUE(contains(backend.all(), "--backend")) << backend.all();
}

TEST(SlurmBackend, DryRunPrintsTheArrayAndMergeScriptsAndSubmitsNothing) {
  TempDir tmp;
  const fs::path file = tmp / "cluster.toml";
  write_text(file, campaign_text("cluster", 1.0, kQuickGrid));
  const Campaign campaign = load_campaign(file);
  const test_support::ProcessResult r =
      spinshear("run " + file.string() +
                    " --backend slurm --dry-run --max-parallel 2"
                    " --sbatch-arg=--partition=short --sbatch-arg=--time=00:30:00",
                tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const fs::path root = fs::absolute(tmp / "cluster.runs");
  EXPECT_TRUE(contains(r.out, "#SBATCH --array=0-2%2")) << r.out;
  EXPECT_TRUE(contains(r.out, "#SBATCH --partition=short")) << r.out;
  EXPECT_TRUE(contains(r.out, "#SBATCH --time=00:30:00")) << r.out;
  EXPECT_TRUE(contains(r.out, "#SBATCH --output=" + (root / "slurm/1/task-%a.out").string()))
      << r.out;
  for (const auto& run : campaign.runs)
    EXPECT_TRUE(contains(r.out, "  " + run.id() + "\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "run-one " + (root / "slurm/1/campaign.toml").string() + " --dir " +
                                  root.string() + " --run \"${runs[$SLURM_ARRAY_TASK_ID]}\""))
      << r.out;
  EXPECT_TRUE(contains(r.out, "merge " + root.string())) << r.out;
  EXPECT_TRUE(contains(r.out, "sbatch --parsable --dependency=afterany:<array job>")) << r.out;
  EXPECT_TRUE(contains(r.out, "#SBATCH --cpus-per-task=1\n")) << r.out;
  EXPECT_FALSE(fs::exists(root));

  // A task asks for the cores of its run's threads.
  std::string threaded = campaign_text("cluster", 1.0, kQuickGrid);
  threaded.replace(threaded.find("[scene]\n"), 8, "[scene]\nthreads = 2\n");
  write_text(file, threaded);
  const test_support::ProcessResult two =
      spinshear("run " + file.string() + " --backend slurm --dry-run", tmp.path());
  ASSERT_EQ(two.exit_code, 0) << two.all();
  const std::string array = two.out.substr(0, two.out.find("-merge"));
  EXPECT_TRUE(contains(array, "#SBATCH --cpus-per-task=2\n")) << two.out;

  // merge = false: the array alone, no merge job (and --wait, which waits for it, is refused);
  // --merge submits it again.
  std::string unmerged = campaign_text("cluster", 1.0, kQuickGrid);
  unmerged.replace(unmerged.find("seed = 5\n"), 9, "seed = 5\nmerge = false\n");
  write_text(file, unmerged);
  const test_support::ProcessResult alone =
      spinshear("run " + file.string() + " --backend slurm --dry-run", tmp.path());
  ASSERT_EQ(alone.exit_code, 0) << alone.all();
  EXPECT_TRUE(contains(alone.out, "#SBATCH --array=0-2")) << alone.out;
  EXPECT_FALSE(contains(alone.out, "merge.sh")) << alone.out;
  EXPECT_FALSE(contains(alone.out, "--dependency")) << alone.out;
  const test_support::ProcessResult wait =
      spinshear("run " + file.string() + " --backend slurm --dry-run --wait", tmp.path());
  EXPECT_EQ(wait.exit_code, 2) << wait.all();
  EXPECT_TRUE(contains(wait.err, "merge = false")) << wait.err;
  const test_support::ProcessResult merged =
      spinshear("run " + file.string() + " --backend slurm --dry-run --merge", tmp.path());
  ASSERT_EQ(merged.exit_code, 0) << merged.all();
  EXPECT_TRUE(contains(merged.out, "merge.sh")) << merged.out;
}

}  // namespace
}  // namespace spinshear::runner
