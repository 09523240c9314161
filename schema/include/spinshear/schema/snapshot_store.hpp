#pragma once
// Frames of a run's state in the `snapshots` table (schema/sql/0004_snapshots.sql): every
// `record.snapshots` steps when asked for, and the final state of every complete run.
#include <cstdint>
#include <optional>
#include <vector>

#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

/// Writes (or replaces) the frame of `run` at `frame.step`.
void write_frame(Store& store, std::int64_t run, const Frame& frame);

/// The frames of `run` without their particles, by step.
std::vector<Frame> list_frames(Store& store, std::int64_t run);

/// The frame of `run` at `step`; throws StoreError naming the file when there is none.
Frame read_frame(Store& store, std::int64_t run, std::uint64_t step);

/// Deletes the frames of `run` after `step` (all of them when there is no step): a resumed
/// run re-creates them exactly once.
void discard_frames_after(Store& store, std::int64_t run, std::optional<std::uint64_t> step);

}  // namespace spinshear::schema
