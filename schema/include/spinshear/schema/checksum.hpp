#pragma once
// The checksum of a checkpoint's engine state (schema.md, "checkpoints"): CRC-32C, the
// Castagnoli polynomial of iSCSI and ext4, which SQLite does not compute itself. The store uses
// the engine's own (the one each checkpoint blob ends with), so there is one implementation.
#include <cstdint>
#include <span>

#include "spinshear/engine/checkpoint.hpp"

namespace spinshear::schema {

/// CRC-32C of `bytes` (reflected polynomial 0x82F63B78, initial and final value 0xFFFFFFFF):
/// crc32c("123456789") = 0xE3069283.
inline std::uint32_t crc32c(std::span<const std::uint8_t> bytes) {
  return engine::crc32c(bytes.data(), bytes.size());
}

}  // namespace spinshear::schema
