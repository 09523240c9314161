#pragma once
// Exact checkpoints as bytes: the engine state and the measurement accumulators, so that a
// restored run continues bit for bit. The engine knows no files: the store keeps the bytes.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The format this build writes (it reads it and every earlier one).
std::uint32_t checkpoint_format_version();
/// The fields of the format, in order, with their types: a change of it needs a new version
/// (tests/engine/checkpoint_test.cpp keeps the fingerprint of each version's layout).
std::string checkpoint_layout();

/// CRC-32C (Castagnoli) of `size` bytes: the checksum a checkpoint ends with.
std::uint32_t crc32c(const std::uint8_t* data, std::size_t size);

/// Where each field of a checkpoint of the current format lies: its name, the offset and
/// size in bytes of its value (a vector's count is the field "<name>.count", its values the
/// field "<name>"). Throws CheckpointError for bytes that are not one.
struct CheckpointField {
  std::string name;
  std::size_t offset = 0, size = 0;
};
std::vector<CheckpointField> checkpoint_fields(const std::vector<std::uint8_t>& bytes);

/// Serialises the simulation (particles, pair list, contacts' memory, open collisions) and
/// the measurement: each field by itself, then a CRC-32C of the whole.
std::vector<std::uint8_t> save_checkpoint(const Simulation& simulation,
                                          const Measurement& measurement);

/// Restores both from bytes written by save_checkpoint for the same scene (formats 1 and 2 of
/// earlier builds are migrated). Throws CheckpointError for foreign, truncated, corrupt (a CRC
/// or any field out of range) or mismatching bytes; nothing is changed then.
void restore_checkpoint(const std::vector<std::uint8_t>& bytes, Simulation& simulation,
                        Measurement& measurement, CollisionSink* sink = nullptr);

}  // namespace spinshear::engine
