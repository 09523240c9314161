#include "spinshear/runner/snapshot_recorder.hpp"

#include <optional>

#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/snapshot_store.hpp"

namespace spinshear::runner {

using schema::discard_frames_after;
using schema::frame_of;
using schema::write_frame;

SnapshotRecorder::SnapshotRecorder(schema::Store& store, std::int64_t run, std::uint64_t every,
                                   const engine::Simulation& simulation, bool resumed)
    : store_(store), run_(run), every_(every) {
  const std::uint64_t step = simulation.step_count();
  discard_frames_after(store_, run_, resumed ? std::optional<std::uint64_t>(step) : std::nullopt);
  // Frames up to the restored step exist already; the next is due at the next multiple.
  next_ = every_ > 0 ? (step / every_ + 1) * every_ : 0;
}

void SnapshotRecorder::at_boundary(const engine::Simulation& simulation,
                                   schema::RecordQueue* queue) {
  if (every_ == 0 || simulation.step_count() < next_) return;
  if (queue != nullptr)
    queue->write([run = run_, frame = frame_of(simulation)](schema::Store& store) {
      write_frame(store, run, frame);
    });
  else
    write_frame(store_, run_, frame_of(simulation));
  next_ = (simulation.step_count() / every_ + 1) * every_;
}

void SnapshotRecorder::at_end(const engine::Simulation& simulation) {
  write_frame(store_, run_, frame_of(simulation, true));
}

}  // namespace spinshear::runner
