// The crash test: SIGKILLs at random moments of `simulate --db`, of `run` (the runner and its
// children together) and of `merge`, each followed by a rerun, must end with stores equal row
// for row, in every table, to those of an uninterrupted run; only the columns of clocks,
// sessions and versions may differ. The suite runs a few seeds; bench/crash_test.sh runs
// more kills (SPINSHEAR_CRASH_SEEDS, SPINSHEAR_CRASH_KILLS).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::schema {
namespace {

namespace fs = std::filesystem;
using test_support::dump;
using test_support::Process;
using test_support::ProcessOptions;
using test_support::ProcessResult;
using test_support::run_spinshear;
using test_support::TempDir;
using Clock = std::chrono::steady_clock;

// Columns that say when, where, by which build and in how many sessions the work was done.
const std::set<std::string> kBookkeeping = {
    "code_version", "host",     "started_at",   "finished_at",
    "saved_at",     "sessions", "wall_seconds", "particle_steps_per_second",
    "cpu_seconds"};

/// Every row of every table of `file` (bookkeeping columns left out), each table in the order
/// of all its columns: equal lists are equal stores.
std::vector<std::string> all_rows(const fs::path& file) {
  std::vector<std::string> rows;
  for (const std::string& table :
       dump(file, "SELECT name FROM sqlite_schema WHERE type = 'table' ORDER BY name")) {
    std::string columns;
    int count = 0;
    for (const std::string& column :
         dump(file, "SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid")) {
      if (kBookkeeping.contains(column)) continue;
      columns += (columns.empty() ? "\"" : ", \"") + column + "\"";
      ++count;
    }
    std::string order;
    for (int k = 1; k <= count; ++k) order += (k > 1 ? ", " : "") + std::to_string(k);
    rows.push_back("-- " + table);
    for (std::string& row :
         dump(file, "SELECT " + columns + " FROM \"" + table + "\" ORDER BY " + order))
      rows.push_back(std::move(row));
  }
  return rows;
}

/// A campaign's folder: its run stores and its merged database.
struct CampaignFolder {
  fs::path root;
  fs::path database() const { return root / "campaign.sqlite"; }
  std::map<std::string, std::vector<std::string>> stores_rows() const {
    std::map<std::string, std::vector<std::string>> stores;
    for (const auto& entry : fs::directory_iterator(root / "runs"))
      stores[entry.path().filename().string()] = all_rows(entry.path() / "run.sqlite");
    return stores;
  }
};

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string describe(const ProcessResult& r) {
  return "exit " + std::to_string(r.exit_code) + ", signal " + std::to_string(r.signal) +
         "\nstderr:\n" + r.err;
}

struct Tally {
  int kills = 0;
  std::size_t rows = 0;
};

/// One chain: starts `arguments` and SIGKILLs it at a moment drawn from what is left of
/// `window` s, `kills` times (the rerun has less to do, so the window shrinks by the moment of
/// each kill), then runs it to its end once more. Returns how many were killed.
int kill_chain(const std::vector<std::string>& arguments, const fs::path& folder, int kills,
               double window, std::mt19937& random, bool whole_group) {
  ProcessOptions group;
  group.own_process_group = whole_group;
  int killed = 0;
  double left = window;
  for (int attempt = 0; attempt < kills; ++attempt) {
    const double moment = std::uniform_real_distribution<double>(0.0, left)(random);
    Process p(arguments, folder, group);
    std::this_thread::sleep_for(std::chrono::duration<double>(moment));
    if (whole_group)
      p.kill_group(SIGKILL);
    else
      p.signal_it(SIGKILL);
    const ProcessResult r = p.wait();
    if (r.signal != SIGKILL) break;  // it had finished: nothing left to interrupt
    ++killed;
    left = std::max(left - moment, 0.1 * window);
  }
  const ProcessResult last = run_spinshear(arguments, folder);
  EXPECT_EQ(last.exit_code, 0) << describe(last);
  return killed;
}

int setting(const char* name, int fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? std::atoi(value) : fallback;
}

TEST(Crash, SigkillsOfSimulateRunAndMergeThenRerunsGiveTheUninterruptedStores) {
  TempDir dir;
  const int seeds = setting("SPINSHEAR_CRASH_SEEDS", 2);
  const int kills = setting("SPINSHEAR_CRASH_KILLS", 2);  // per command and seed

  // The uninterrupted references.
  auto simulate = [](const fs::path& db) {
    return std::vector<std::string>{"simulate",
                                    "--quiet",
                                    "--db",
                                    db.string(),
                                    "--record",
                                    "all",
                                    "--box",
                                    "16",
                                    "--gamma-dot",
                                    "1e-2",
                                    "--warmup-strain",
                                    "0.5",
                                    "--measure-strain",
                                    "8",
                                    "--sample-every",
                                    "20",
                                    "--seed",
                                    "3",
                                    "--checkpoint-every",
                                    "300",
                                    "--checkpoint-seconds",
                                    "0"};
  };
  const auto reference_store = dir / "reference.sqlite";
  auto start = Clock::now();
  ASSERT_EQ(run_spinshear(simulate(reference_store), dir.path()).exit_code, 0);
  const double simulate_seconds = seconds_since(start);
  const auto reference_rows = all_rows(reference_store);

  const auto campaign = dir / "crash.toml";
  test_support::write_text(
      campaign,
      "[campaign]\nname = \"crash\"\nseed = 7\n\n[scene]\nbox = 14.0\n"
      "warmup_strain = 0.5\nmeasure_strain = 10\nsample_interval = 20\n"
      "gr_interval = 5\nrecord = { collisions = true, samples = true, gr = true }\n"
      "checkpoint_seconds = 0.05\n\n[[grid]]\nnu = [0.5, 0.7]\nmu = [0.2, 0.4]\n"
      "gamma_dot = 1e-2\n");
  auto run = [&campaign](const fs::path& folder) {
    return std::vector<std::string>{"run", campaign.string(), "--quiet",      "--jobs",
                                    "2",   "--dir",           folder.string()};
  };
  const CampaignFolder reference_campaign{dir / "reference.runs"};
  start = Clock::now();
  ASSERT_EQ(run_spinshear(run(reference_campaign.root), dir.path()).exit_code, 0);
  const double run_seconds = seconds_since(start);
  const auto reference_runs = reference_campaign.stores_rows();
  const auto reference_database = all_rows(reference_campaign.database());
  start = Clock::now();
  const auto merged_once = dir / "merged-once.sqlite";
  ASSERT_EQ(
      run_spinshear({"merge", reference_campaign.root.string(), "--out", merged_once.string()},
                    dir.path())
          .exit_code,
      0);
  const double merge_seconds = seconds_since(start);
  ASSERT_EQ(all_rows(merged_once), reference_database);

  // Chains of two kills each, every chain from nothing, until `kills` per command and seed.
  constexpr int kKillsPerChain = 2;
  Tally simulated, ran, merged;
  for (int seed = 1; seed <= seeds; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 random(static_cast<std::mt19937::result_type>(seed));
    const auto round = dir / ("seed-" + std::to_string(seed));
    fs::create_directory(round);
    auto chains = [&](Tally& tally, const std::function<void()>& clean,
                      const std::function<int()>& chain,
                      const std::function<std::size_t()>& check) {
      for (int attempt = 0; tally.kills < seed * kills && attempt < 3 * kills; ++attempt) {
        clean();
        tally.kills += chain();
        tally.rows += check();
      }
    };

    const auto store = round / "killed.sqlite";
    chains(
        simulated,
        [&] {
          for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(store.string() + suffix);
        },
        [&] {
          return kill_chain(simulate(store), round, kKillsPerChain, simulate_seconds, random,
                            false);
        },
        [&] {
          const auto rows = all_rows(store);
          EXPECT_TRUE(rows == reference_rows)
              << "simulate: the store differs from the uninterrupted one";
          return rows.size();
        });

    const CampaignFolder folder{round / "crash.runs"};
    chains(
        ran, [&] { fs::remove_all(folder.root); },
        [&] {
          return kill_chain(run(folder.root), round, kKillsPerChain, run_seconds, random, true);
        },
        [&] {
          const auto stores = folder.stores_rows();
          EXPECT_TRUE(stores == reference_runs)
              << "run: the run stores differ from the uninterrupted ones";
          const auto database = all_rows(folder.database());
          EXPECT_TRUE(database == reference_database) << "run: campaign.sqlite differs";
          std::size_t rows = database.size();
          for (const auto& [id, store_rows] : stores) rows += store_rows.size();
          return rows;
        });

    const auto out = round / "merged.sqlite";
    chains(
        merged,
        [&] {
          for (const char* suffix : {"", "-wal", "-shm", ".lock"})
            fs::remove(out.string() + suffix);
        },
        [&] {
          return kill_chain({"merge", folder.root.string(), "--out", out.string()}, round,
                            kKillsPerChain, merge_seconds, random, false);
        },
        [&] {
          const auto rows = all_rows(out);
          EXPECT_TRUE(rows == reference_database) << "merge: the database differs";
          return rows.size();
        });
  }
  const int total = simulated.kills + ran.kills + merged.kills;
  std::cout << "crash test: " << seeds << " seeds, " << total << " kills survived (simulate "
            << simulated.kills << ", run " << ran.kills << ", merge " << merged.kills << "), "
            << simulated.rows + ran.rows + merged.rows
            << " rows compared with the uninterrupted stores; reference times simulate "
            << simulate_seconds << " s, run " << run_seconds << " s, merge " << merge_seconds
            << " s\n";
  // Kills land before the command ends often enough to interrupt every kind as often as asked.
  EXPECT_GE(simulated.kills, seeds * kills);
  EXPECT_GE(ran.kills, seeds * kills);
  EXPECT_GE(merged.kills, seeds * kills);
}

}  // namespace
}  // namespace spinshear::schema
