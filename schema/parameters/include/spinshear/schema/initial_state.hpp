#pragma once
// Runs that start from a packing made elsewhere: a LAMMPS data file of disks (read by
// schema/lammps_files.hpp) becomes the RunSpec's initial state (the run's start from it:
// runner/start_simulation.hpp).
#include <filesystem>
#include <memory>

#include "spinshear/schema/run_spec.hpp"

namespace spinshear::schema {

/// Reads `file` (InterchangeError naming the file and what does not fit); disks overlapping
/// by more than `overlap_tolerance` [a] are refused.
std::shared_ptr<const InitialState> load_initial_state(const std::filesystem::path& file,
                                                       double overlap_tolerance);

/// Makes `spec` start from `initial`: scene.box is the file's L and scene.nu its N π a²/L²
/// (so the scene's N is the file's). Throws engine::SceneError with key "initial" when the
/// file's box or density is outside what a scene allows (physics.md §1).
void start_from(RunSpec& spec, std::shared_ptr<const InitialState> initial);

}  // namespace spinshear::schema
