// The cost of recording every collision (issue 3): the reference scene (ν = 0.7, μ = 0.3,
// γ̇ = 1e-3, L = 200, N = 8913) stepped from the same states with and without recording, and
// the store's own costs: one row per collision and one checkpoint per commit.
//
//   store_bench [--rounds 9] [--steps 2000] [--warmup 20000] [--db FILE]
//
// Every round restores one state into three simulations and runs the same steps in each, in
// rotating order, so that all modes compute the identical trajectory (recording never changes
// it) under the same machine load; the table shows medians over the rounds of the thread's CPU
// time (robust when other processes share the machine) and of the wall clock.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "reference_scene.hpp"
#include "spinshear/engine/checkpoint.hpp"
#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace {

using namespace spinshear;
// Both clocks at once: the thread's CPU time and the wall clock.
struct Clock {
  double cpu, wall;
  static Clock now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return {static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec),
            std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count()};
  }
  Clock operator-(const Clock& o) const { return {cpu - o.cpu, wall - o.wall}; }
  Clock operator+(const Clock& o) const { return {cpu + o.cpu, wall + o.wall}; }
};

Clock seconds(const Clock& start) { return Clock::now() - start; }

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::uint64_t option(int argc, char** argv, const char* name, std::uint64_t fallback) {
  for (int k = 1; k + 1 < argc; ++k)
    if (std::strcmp(argv[k], name) == 0) return std::strtoull(argv[k + 1], nullptr, 10);
  return fallback;
}

std::string text_option(int argc, char** argv, const char* name, std::string fallback) {
  for (int k = 1; k + 1 < argc; ++k)
    if (std::strcmp(argv[k], name) == 0) return argv[k + 1];
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t rounds = option(argc, argv, "--rounds", 9);
  const std::uint64_t steps = option(argc, argv, "--steps", 2000);
  const std::uint64_t warmup = option(argc, argv, "--warmup", 20000);
  const std::filesystem::path db =
      text_option(argc, argv, "--db", (std::filesystem::temp_directory_path() / "store_bench.sqlite").string());
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);

  const engine::Scene scene = bench::reference_scene();
  std::fprintf(stderr, "preparing the reference scene (N = %llu) and %llu warm-up steps...\n",
               static_cast<unsigned long long>(scene.particle_count()),
               static_cast<unsigned long long>(warmup));
  engine::Simulation plain(scene), tracked(scene), stored(scene);
  engine::Measurement measurement(plain);
  plain.advance(warmup);

  schema::RunSpec spec;
  spec.scene = scene;
  spec.protocol.warmup_steps = 0;
  spec.protocol.measure_steps = rounds * steps;
  spec.record = {true, false, false};
  schema::Store store(db);
  schema::RunWriter writer(store, spec);
  schema::RecordBuffer discarded, buffer, none;

  struct Series {
    std::vector<double> cpu, wall;
    void add(const Clock& c, double scale = 1.0) {
      cpu.push_back(c.cpu * scale);
      wall.push_back(c.wall * scale);
    }
  };
  Series plain_step, tracked_step, stored_step, insert_row, checkpoint_cost, tracked_ratio, stored_ratio;
  std::vector<double> checkpoint_bytes;
  std::vector<double> rows_per_round;
  double rows_so_far = 0;
  for (std::uint64_t round = 0; round < rounds; ++round) {
    const std::vector<std::uint8_t> state = engine::save_checkpoint(plain, measurement);
    engine::Measurement m1(tracked), m2(stored);
    engine::restore_checkpoint(state, tracked, m1);
    engine::restore_checkpoint(state, stored, m2);
    tracked.start_tracking(&discarded);
    stored.start_tracking(&buffer);
    Clock t_plain{}, t_tracked{}, t_stored{};
    for (std::uint64_t k = 0; k < 3; ++k) {
      const std::uint64_t mode = (round + k) % 3;
      const auto start = Clock::now();
      if (mode == 0) {
        plain.advance(steps);
        t_plain = seconds(start);
      } else if (mode == 1) {
        tracked.advance(steps);
        t_tracked = seconds(start);
      } else {
        stored.advance(steps);
        t_stored = seconds(start);
      }
    }
    discarded.clear();
    // A real checkpoint: the exact state serialised and committed (without the records).
    const auto checkpoint_start = Clock::now();
    const std::vector<std::uint8_t> bytes = engine::save_checkpoint(stored, m2);
    writer.commit_checkpoint(none, bytes, {stored.step_count(), 1.0, 0});
    checkpoint_cost.add(seconds(checkpoint_start));
    checkpoint_bytes.push_back(static_cast<double>(bytes.size()));
    tracked.stop_tracking();
    stored.stop_tracking();
    discarded.clear();
    rows_per_round.push_back(static_cast<double>(buffer.collisions().size()) - rows_so_far);
    rows_so_far = static_cast<double>(buffer.collisions().size());

    const double per_step = 1.0 / static_cast<double>(steps);
    plain_step.add(t_plain, per_step);
    tracked_step.add(t_tracked, per_step);
    stored_step.add(t_stored, per_step);
    tracked_ratio.cpu.push_back(t_tracked.cpu / t_plain.cpu);
    tracked_ratio.wall.push_back(t_tracked.wall / t_plain.wall);
    std::fprintf(stderr, "round %llu/%llu (cpu): plain %.1f us/step, tracked %+.1f%%, buffered %+.1f%%\n",
                 static_cast<unsigned long long>(round + 1), static_cast<unsigned long long>(rounds),
                 1e6 * t_plain.cpu * per_step, 100 * (t_tracked.cpu / t_plain.cpu - 1),
                 100 * (t_stored.cpu / t_plain.cpu - 1));
  }
  // The records go into the store as in a run: one transaction of prepared inserts (a run
  // commits every 2^18 records or 600 s; here all rounds' records at once) ...
  const double rows = static_cast<double>(buffer.collisions().size());
  const auto insert_start = Clock::now();
  writer.commit_checkpoint(buffer, {0}, {stored.step_count(), 1.0, 0});
  const Clock insert = seconds(insert_start);
  insert_row.add(insert, 1.0 / rows);
  // The indexes a campaign database builds when the run is merged (not part of the run).
  const auto index_start = Clock::now();
  store.execute(schema::campaign_indexes_sql());
  const Clock index = seconds(index_start);
  const double collisions_per_step = rows / static_cast<double>(rounds * steps);
  for (std::size_t k = 0; k < plain_step.cpu.size(); ++k) {
    const double per_round = rows_per_round[k] / static_cast<double>(steps);
    const double store_cpu = stored_step.cpu[k] + per_round * insert_row.cpu[0];
    const double store_wall = stored_step.wall[k] + per_round * insert_row.wall[0];
    stored_ratio.cpu.push_back(store_cpu / plain_step.cpu[k]);
    stored_ratio.wall.push_back(store_wall / plain_step.wall[k]);
    stored_step.cpu[k] = store_cpu;
    stored_step.wall[k] = store_wall;
  }

  const double step = median(plain_step.cpu);
  const double row = median(insert_row.cpu);
  const double checkpoint = median(checkpoint_cost.cpu);
  std::printf("reference scene: N = %llu, nu = 0.7, mu = 0.3, gamma_dot = 1e-3, L = 200; "
              "%llu rounds of %llu steps after %llu warm-up steps\n",
              static_cast<unsigned long long>(plain.size()), static_cast<unsigned long long>(rounds),
              static_cast<unsigned long long>(steps), static_cast<unsigned long long>(warmup));
  std::printf("collisions per step: %.3f; store: %s\n\n", collisions_per_step, db.c_str());
  std::printf("%-40s %10s %10s %10s %10s\n", "mode (medians over rounds)", "cpu us/st", "vs plain",
              "wall us/st", "vs plain");
  auto line = [](const char* name, const Series& t, const Series* ratio) {
    if (ratio == nullptr) {
      std::printf("%-40s %10.2f %10s %10.2f %10s\n", name, 1e6 * median(t.cpu), "", 1e6 * median(t.wall), "");
    } else {
      std::printf("%-40s %10.2f %+9.2f%% %10.2f %+9.2f%%\n", name, 1e6 * median(t.cpu),
                  100 * (median(ratio->cpu) - 1), 1e6 * median(t.wall), 100 * (median(ratio->wall) - 1));
    }
  };
  line("no recording", plain_step, nullptr);
  line("engine collision tracking only", tracked_step, &tracked_ratio);
  line("tracking + every collision into SQLite", stored_step, &stored_ratio);
  std::printf("(the last line: the steps recording into memory plus their rows' share of the insert)\n");
  std::printf("\nstore costs (cpu): %.2f us per collision row (%.0f rows in one transaction): %.2f%% of "
              "the step time; "
              "%.1f ms per checkpoint of %.2f MB\n",
              1e6 * row, rows, 100 * row * collisions_per_step / step, 1e3 * checkpoint,
              median(checkpoint_bytes) / 1e6);
  // A checkpoint is taken every 600 s of wall clock by default, or after 2^18 records.
  const double steps_per_checkpoint =
      std::min(600.0 / step, static_cast<double>(std::size_t{1} << 18) / std::max(collisions_per_step, 1e-9));
  std::printf("checkpoints amortised at the defaults (every %.0f steps): %.4f%% of the step time; "
              "at --checkpoint-every 10000: %.3f%%\n",
              steps_per_checkpoint, 100 * checkpoint / (steps_per_checkpoint * step),
              100 * checkpoint / (10000 * step));
  std::printf("campaign indexes, built by merge_store and not by the run: %.2f us per collision\n",
              1e6 * index.cpu / rows);
  return 0;
}
