#pragma once
// Frames of a run's state in the `snapshots` table (schema/sql/0004_snapshots.sql): every
// `record.snapshots` steps when asked for, and the final state of every complete run.
#include <cstdint>
#include <optional>
#include <vector>

#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::schema {

/// The state of `simulation` now, as a frame (forces are not kept).
Frame frame_of(const engine::Simulation& simulation, bool final = false);

/// Writes (or replaces) the frame of `run` at `frame.step`.
void write_frame(Store& store, std::int64_t run, const Frame& frame);

/// The frames of `run` without their particles, by step.
std::vector<Frame> list_frames(Store& store, std::int64_t run);

/// The frame of `run` at `step`; throws StoreError naming the file when there is none.
Frame read_frame(Store& store, std::int64_t run, std::uint64_t step);

/// Deletes the frames of `run` after `step` (all of them when there is no step): a resumed
/// run re-creates them exactly once.
void discard_frames_after(Store& store, std::int64_t run, std::optional<std::uint64_t> step);

/// Takes the frames of a run while it is executed: at the first sample boundary at or after
/// each multiple of `every` steps (0: none), and the final state. Constructed after the
/// simulation is placed or restored; it discards frames the restored state has not reached.
class SnapshotRecorder {
 public:
  SnapshotRecorder(Store& store, std::int64_t run, std::uint64_t every,
                   const engine::Simulation& simulation, bool resumed);
  /// At a sample boundary (a pause point of the protocol).
  void at_boundary(const engine::Simulation& simulation);
  /// Before the run's completion is committed.
  void at_end(const engine::Simulation& simulation);

 private:
  Store& store_;
  std::int64_t run_;
  std::uint64_t every_;
  std::uint64_t next_;  ///< the next multiple of every_ due
};

}  // namespace spinshear::schema
