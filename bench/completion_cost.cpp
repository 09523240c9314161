// What a run's completion spends on its collisions: the one pass of
// schema::write_collision_aggregates (collision_ranges, the roughness tables and, from schema
// version 11, the collision sums) over every run of a store, in a transaction that is rolled
// back, so the store is left as it was (with --commit, one round that is kept: how a store
// written before gets what its completion would write now). Prints the CPU seconds of each
// round and their median.
// Usage: completion_cost STORE [ROUNDS | --commit | --read-span]   (STORE must be writable: a copy)
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/store.hpp"

namespace schema = spinshear::schema;

namespace {
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: completion_cost STORE [ROUNDS | --commit | --read-span]\n");
    return 2;
  }
  const bool commit = argc == 3 && std::string(argv[2]) == "--commit";
  const bool read_span = argc == 3 && std::string(argv[2]) == "--read-span";
  int rounds = 3;
  if (commit)
    rounds = 1;
  else if (argc == 3 && !read_span)
    rounds = std::max(1, std::stoi(argv[2]));
  schema::Store store(argv[1]);
  std::vector<std::int64_t> runs;
  schema::Statement keys = store.prepare("SELECT run FROM runs ORDER BY run");
  while (keys.step()) runs.push_back(keys.column_int(0));
  keys = schema::Statement();
  std::vector<double> seconds;
  std::uint64_t collisions = 0;
  for (int round = 0; round < rounds; ++round) {
    collisions = 0;
    const double start = cpu_seconds();
    {
      schema::Transaction transaction(store);  // rolled back unless --commit
      for (const std::int64_t run : runs) {
        // As a run written in one session completes: its writer knows the rows' span. With
        // --read-span, as a resumed or grown one: the span is read from the rows first.
        std::optional<schema::CollisionRange> span;
        if (!read_span) span = schema::collision_range(store, run);
        collisions += schema::write_collision_aggregates(store, run, span).collisions;
      }
      if (commit) transaction.commit();
    }
    seconds.push_back(cpu_seconds() - start);
    std::printf("round %d: %.3f s CPU, %llu collisions, %.3f s per million\n", round + 1,
                seconds.back(), static_cast<unsigned long long>(collisions),
                seconds.back() * 1e6 / static_cast<double>(std::max<std::uint64_t>(collisions, 1)));
  }
  std::sort(seconds.begin(), seconds.end());
  const double median = seconds[seconds.size() / 2];
  std::printf("median %.3f s CPU, %.3f s per million collisions\n", median,
              median * 1e6 / static_cast<double>(std::max<std::uint64_t>(collisions, 1)));
  return 0;
}
