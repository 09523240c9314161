// The cost of recording every collision (issue 3): the reference scene (ν = 0.7, μ = 0.3,
// γ̇ = 1e-3, L = 200, N = 8913) stepped from the same states with and without recording, and
// the store's own costs: one row per collision and one checkpoint per commit.
//
//   store_bench [--rounds 9] [--steps 2000] [--chunk 20] [--warmup 20000] [--db FILE]
//
// Every round restores one state into three simulations: plain, plain again (the control) and
// tracking every collision into a record buffer, as a run does. All three compute the same
// trajectory (recording never changes it). They advance in short chunks taken in rotating
// order, so that the three see the same machine load; each chunk gives paired ratios
// (tracked / plain and plain again / plain), and the table shows their medians with a 95 %
// interval. The control is the noise floor: on a quiet machine it reads 0 %. After each round
// its records are committed as a run commits them (one transaction of prepared inserts), and a
// real checkpoint is saved; both are timed. Times are the thread's CPU time (robust when other
// processes share the machine) and the wall clock.
#include <fmt/format.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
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
#include "spinshear/runner/run_row.hpp"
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
    return {
        static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec),
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count()};
  }
  Clock operator-(const Clock& o) const { return {cpu - o.cpu, wall - o.wall}; }
  Clock operator+(const Clock& o) const { return {cpu + o.cpu, wall + o.wall}; }
};

Clock seconds(const Clock& start) {
  return Clock::now() - start;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The median and its 95 % distribution-free interval: the order statistics n/2 ∓ 0.98 √n.
std::array<double, 3> median_interval(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  const double half_width = 0.98 * std::sqrt(n);
  const auto at = [&](double rank) {
    return values[static_cast<std::size_t>(std::clamp(rank, 0.0, n - 1.0))];
  };
  return {median(values), at(std::floor(n / 2 - half_width)),
          at(std::ceil(n / 2 + half_width) - 1)};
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
  const std::uint64_t chunk = std::max<std::uint64_t>(1, option(argc, argv, "--chunk", 20));
  const std::uint64_t chunks =
      std::max<std::uint64_t>(1, option(argc, argv, "--steps", 2000) / chunk);
  const std::uint64_t steps = chunks * chunk;
  const std::uint64_t warmup = option(argc, argv, "--warmup", 20000);
  const std::filesystem::path db = text_option(
      argc, argv, "--db", (std::filesystem::temp_directory_path() / "store_bench.sqlite").string());
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);

  const engine::Scene scene = bench::reference_scene();
  fmt::print(stderr, "preparing the reference scene (N = {}) and {} warm-up steps...\n",
             scene.particle_count(), warmup);
  engine::Simulation plain(scene), control(scene), tracked(scene);
  engine::Measurement measurement(plain);
  plain.advance(warmup);

  schema::RunSpec spec;
  spec.scene = scene;
  spec.protocol.warmup_steps = 0;
  spec.protocol.measure_steps = rounds * steps;
  spec.record = {true, false, false};
  schema::Store store(db);
  schema::RunWriter writer(store, runner::run_row(spec));
  schema::RecordBuffer buffer, none;

  struct Series {
    std::vector<double> cpu, wall;
    void add(const Clock& c, double scale = 1.0) {
      cpu.push_back(c.cpu * scale);
      wall.push_back(c.wall * scale);
    }
  };
  Series plain_step, control_step, tracked_step, tracked_ratio, control_ratio, insert_row,
      checkpoint_cost;
  std::vector<double> checkpoint_bytes;
  double rows = 0;
  const double per_step = 1.0 / static_cast<double>(chunk);
  for (std::uint64_t round = 0; round < rounds; ++round) {
    const std::vector<std::uint8_t> state = engine::save_checkpoint(plain, measurement);
    engine::Measurement m1(control), m2(tracked);
    engine::restore_checkpoint(state, control, m1);
    engine::restore_checkpoint(state, tracked, m2);
    tracked.start_tracking(&buffer);
    engine::Simulation* const modes[3] = {&plain, &control, &tracked};
    for (std::uint64_t c = 0; c < chunks; ++c) {
      Clock t[3]{};
      for (std::uint64_t k = 0; k < 3; ++k) {
        const std::uint64_t mode = (round + c + k) % 3;
        const auto start = Clock::now();
        modes[mode]->advance(chunk);
        t[mode] = seconds(start);
      }
      plain_step.add(t[0], per_step);
      control_step.add(t[1], per_step);
      tracked_step.add(t[2], per_step);
      tracked_ratio.cpu.push_back(t[2].cpu / t[0].cpu);
      tracked_ratio.wall.push_back(t[2].wall / t[0].wall);
      control_ratio.cpu.push_back(t[1].cpu / t[0].cpu);
      control_ratio.wall.push_back(t[1].wall / t[0].wall);
    }
    tracked.stop_tracking();  // hands over the collisions still going (complete = 0)
    // The round's records into the store as a run commits them: one transaction of prepared
    // inserts with a checkpoint row (here a one-byte state, so that only the rows are timed) ...
    const double round_rows = static_cast<double>(buffer.collisions().size());
    rows += round_rows;
    const auto insert_start = Clock::now();
    writer.commit_checkpoint(buffer, {0}, {tracked.step_count(), 1.0, 0});
    insert_row.add(seconds(insert_start), 1.0 / round_rows);
    // ... and a real checkpoint: the exact state serialised and committed.
    const auto checkpoint_start = Clock::now();
    const std::vector<std::uint8_t> bytes = engine::save_checkpoint(tracked, m2);
    writer.commit_checkpoint(none, bytes, {tracked.step_count(), 1.0, 0});
    checkpoint_cost.add(seconds(checkpoint_start));
    checkpoint_bytes.push_back(static_cast<double>(bytes.size()));
    const auto last = tracked_ratio.cpu.end() - static_cast<std::ptrdiff_t>(chunks);
    fmt::print(stderr,
               "round {}/{} (cpu): plain {:.1f} us/step, control {:+.2f}%, tracked {:+.2f}%, "
               "{:.2f} us/row\n",
               round + 1, rounds,
               1e6 * median({plain_step.cpu.end() - static_cast<std::ptrdiff_t>(chunks),
                             plain_step.cpu.end()}),
               100 * (median({control_ratio.cpu.end() - static_cast<std::ptrdiff_t>(chunks),
                              control_ratio.cpu.end()}) -
                      1),
               100 * (median({last, tracked_ratio.cpu.end()}) - 1), 1e6 * insert_row.cpu.back());
  }
  // The indexes a campaign database builds when the run is merged (not part of the run).
  const auto index_start = Clock::now();
  store.execute(schema::campaign_indexes_sql());
  const Clock index = seconds(index_start);

  const double collisions_per_step = rows / static_cast<double>(rounds * steps);
  const double step = median(plain_step.cpu), step_wall = median(plain_step.wall);
  const double row = median(insert_row.cpu), row_wall = median(insert_row.wall);
  const double checkpoint = median(checkpoint_cost.cpu);
  fmt::print(
      "reference scene: N = {}, nu = 0.7, mu = 0.3, gamma_dot = 1e-3, L = 200; "
      "{} rounds of {} chunks of {} steps after {} warm-up steps\n",
      plain.size(), rounds, chunks, chunk, warmup);
  fmt::print("collisions per step: {:.3f}; store: {}\n\n", collisions_per_step, db.string());
  fmt::print("{:<44} {:>10} {:>22} {:>10} {:>22}\n", "mode (medians over chunks, 95% interval)",
             "cpu us/st", "vs plain", "wall us/st", "vs plain");
  auto line = [](const char* name, double cpu_us, double wall_us,
                 const std::vector<double>* cpu_ratio, const std::vector<double>* wall_ratio) {
    if (cpu_ratio == nullptr) {
      fmt::print("{:<44} {:>10.2f} {:>22} {:>10.2f}\n", name, cpu_us, "", wall_us);
      return;
    }
    const auto [c, c_lo, c_hi] = median_interval(*cpu_ratio);
    const auto [w, w_lo, w_hi] = median_interval(*wall_ratio);
    fmt::print(
        "{:<44} {:>10.2f} {:>+7.2f}% [{:>+5.2f}, {:>+5.2f}] {:>10.2f} {:>+7.2f}% [{:>+5.2f}, "
        "{:>+5.2f}]\n",
        name, cpu_us, 100 * (c - 1), 100 * (c_lo - 1), 100 * (c_hi - 1), wall_us, 100 * (w - 1),
        100 * (w_lo - 1), 100 * (w_hi - 1));
  };
  line("no recording", 1e6 * step, 1e6 * step_wall, nullptr, nullptr);
  line("no recording again (control: the noise)", 1e6 * median(control_step.cpu),
       1e6 * median(control_step.wall), &control_ratio.cpu, &control_ratio.wall);
  line("engine collision tracking", 1e6 * median(tracked_step.cpu), 1e6 * median(tracked_step.wall),
       &tracked_ratio.cpu, &tracked_ratio.wall);
  // Recording in all: the tracked step plus each step's share of the inserts.
  std::vector<double> total_cpu = tracked_ratio.cpu, total_wall = tracked_ratio.wall;
  for (double& r : total_cpu) r += collisions_per_step * row / step;
  for (double& r : total_wall) r += collisions_per_step * row_wall / step_wall;
  line("tracking + every collision into SQLite",
       1e6 * (median(tracked_step.cpu) + collisions_per_step * row),
       1e6 * (median(tracked_step.wall) + collisions_per_step * row_wall), &total_cpu, &total_wall);
  fmt::print(
      "\nstore costs (cpu, medians over rounds): {:.2f} us per collision row (about {:.0f} rows "
      "per transaction): {:.2f}% of the step time; {:.1f} ms per checkpoint of {:.2f} MB\n",
      1e6 * row, rows / static_cast<double>(rounds), 100 * row * collisions_per_step / step,
      1e3 * checkpoint, median(checkpoint_bytes) / 1e6);
  // A checkpoint is taken every 600 s of wall clock by default, or after 2^18 records.
  const double steps_per_checkpoint =
      std::min(600.0 / step,
               static_cast<double>(std::size_t{1} << 18) / std::max(collisions_per_step, 1e-9));
  fmt::print(
      "checkpoints amortised at the defaults (every {:.0f} steps): {:.4f}% of the step time; "
      "at --checkpoint-every 10000: {:.3f}%\n",
      steps_per_checkpoint, 100 * checkpoint / (steps_per_checkpoint * step),
      100 * checkpoint / (10000 * step));
  fmt::print("campaign indexes, built by merge_store and not by the run: {:.2f} us per collision\n",
             1e6 * index.cpu / rows);
  return 0;
}
