#pragma once
// Exact checkpoints as bytes: the engine state and the measurement accumulators, so that a
// restored run continues bit for bit. The engine knows no files: the store keeps the bytes.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Serialises the simulation (particles, pair list, open collisions) and the measurement.
std::vector<std::uint8_t> save_checkpoint(const Simulation& simulation,
                                          const Measurement& measurement);

/// Restores both from bytes written by save_checkpoint for the same scene. Throws
/// CheckpointError for foreign, truncated or mismatching bytes; nothing is changed then.
void restore_checkpoint(const std::vector<std::uint8_t>& bytes, Simulation& simulation,
                        Measurement& measurement, CollisionSink* sink = nullptr);

}  // namespace spinshear::engine
