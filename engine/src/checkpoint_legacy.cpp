// Formats 1 to 3 of a checkpoint: the fields of the current format (checkpoint_state.hpp) with
// the structs as raw bytes (their padding included) and 31 observables, 3 with the drift series
// and the ladder after them; read and migrated to the current state. Their scenes had no later
// parameter.
#include <cstdint>
#include <string>

#include "checkpoint_state.hpp"

namespace spinshear::engine::checkpoint_io {

namespace {

void skip_padding(Reader& r, std::size_t bytes) {
  for (std::size_t k = 0; k < bytes; ++k) {
    std::uint8_t byte = 0;
    r.scalar("padding", byte);
  }
}

// Blocking levels as raw structs: 40 bytes each, 4 × 8, a bool and 7 of padding.
void read_raw_levels(Reader& r, const char* name, Levels& out) {
  std::uint64_t count = 0;
  r.scalar(name, count);
  if (count > 64) corrupt(std::string(name) + " claims " + std::to_string(count) + " levels");
  out.resize(count);
  for (OnlineBlocking::Level& level : out) {
    transfer_level(r, level);
    skip_padding(r, 7);
  }
}

}  // namespace

void read_raw_format(Reader& r, std::uint32_t version, EngineState& s, Series& series,
                     MeasurementState& m) {
  constexpr std::size_t kFormat2Observables = 31;
  if (kObservableCount != kFormat2Observables)
    throw CheckpointError("checkpoint format " + std::to_string(version) + " holds " +
                          std::to_string(kFormat2Observables) + " observables, this build has " +
                          std::to_string(kObservableCount) + ": the run cannot resume from it");
  transfer_head(r, s, Particles::kFields.size() - 1);  // no radius
  if (version >= 2) r.vector("storage_ids", s.storage_ids);
  r.flag("tracking", s.tracking);
  r.vector("pair_slot", s.pair_slot);
  std::uint64_t open = 0;
  r.scalar("open_collisions", open);
  if (open > 1u << 30) corrupt("open_collisions claims " + std::to_string(open));
  s.open_collisions.resize(open);
  for (OpenCollision& c : s.open_collisions) {  // 64 bytes: the fields and 3 of padding
    transfer_collision(r, c, false);
    skip_padding(r, 3);
  }
  r.vector("free_slots", s.free_slots);
  for (Levels& levels : series.levels) read_raw_levels(r, "blocking", levels);
  read_raw_levels(r, "g0", series.g0);
  transfer_sums(r, m, false);
  if (version < 3) return;
  // The drift series and the ladder, each Pending as 24 bytes without padding.
  transfer_drift_and_ladder(
      r, series, [&r](const char* name, Levels& levels) { read_raw_levels(r, name, levels); });
}

}  // namespace spinshear::engine::checkpoint_io
