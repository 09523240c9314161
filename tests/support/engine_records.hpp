#pragma once
// For the engine tests: a sink that keeps every collision record, and exact (bitwise)
// comparison of arrays of doubles.
#include <cstring>
#include <vector>

#include "spinshear/engine/simulation.hpp"

namespace spinshear::test_support {

struct Recorder : engine::CollisionSink {
  std::vector<engine::CollisionRecord> records;
  void on_collision(const engine::CollisionRecord& r) override { records.push_back(r); }
};

inline bool same_bits(const void* a, const void* b, std::size_t bytes) {
  return std::memcmp(a, b, bytes) == 0;
}
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && same_bits(a.data(), b.data(), a.size() * sizeof(double));
}

}  // namespace spinshear::test_support
