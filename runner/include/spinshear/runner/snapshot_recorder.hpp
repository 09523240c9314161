#pragma once
// The snapshots of a run while it executes (record.snapshots, docs/lammps-ovito.md): frames of
// the simulation written into the store's snapshots table at sample boundaries, and the final
// state of a complete run.
#include <cstdint>

#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/record_queue.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

/// Takes the frames of a run while it is executed: at the first sample boundary at or after
/// each multiple of `every` steps (0: none), and the final state. Constructed after the
/// simulation is placed or restored; it discards frames the restored state has not reached.
class SnapshotRecorder {
 public:
  SnapshotRecorder(schema::Store& store, std::int64_t run, std::uint64_t every,
                   const engine::Simulation& simulation, bool resumed);
  /// At a sample boundary (a pause point of the protocol). With `queue`, the frame is written
  /// by its writer thread in its place among the records.
  void at_boundary(const engine::Simulation& simulation, schema::RecordQueue* queue = nullptr);
  /// Before the run's completion is committed.
  void at_end(const engine::Simulation& simulation);

 private:
  schema::Store& store_;
  std::int64_t run_;
  std::uint64_t every_;
  std::uint64_t next_;  ///< the next multiple of every_ due
};

}  // namespace spinshear::runner
