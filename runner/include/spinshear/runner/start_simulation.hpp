#pragma once
// A run's start: the simulation placed by the engine, or from the initial state a run was given
// (schema/initial_state.hpp), with which execute_run and the cost calibration begin.
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/run_spec.hpp"

namespace spinshear::runner {

/// spec.initial's disks with the scene's initial velocities (physics.md §3) when the file has
/// none. Needs spec.initial.
engine::Particles initial_particles(const schema::RunSpec& spec);

/// The simulation a run starts with: from spec.initial's disks as they are when the spec has
/// an initial state (no random placement is made, so a packing denser than placement reaches
/// starts too), else from disks the engine places.
engine::Simulation start_simulation(const schema::RunSpec& spec);

}  // namespace spinshear::runner
