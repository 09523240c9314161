#include "spinshear/runner/start_simulation.hpp"

#include <stdexcept>

#include "spinshear/engine/initial_state.hpp"

namespace spinshear::runner {

engine::Particles initial_particles(const schema::RunSpec& spec) {
  if (!spec.initial) throw std::logic_error("initial_particles: the run has no initial state");
  engine::Particles particles = spec.initial->particles;
  if (!spec.initial->has_velocities) engine::assign_velocities(spec.scene, particles);
  return particles;
}

engine::Simulation start_simulation(const schema::RunSpec& spec) {
  if (!spec.initial) return engine::Simulation(spec.scene, spec.numerical);
  return engine::Simulation(spec.scene, initial_particles(spec), spec.numerical);
}

}  // namespace spinshear::runner
