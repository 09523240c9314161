// frame_of (lammps_files.hpp): the state of a simulation as a frame.
#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/lammps_files.hpp"

namespace spinshear::schema {

Frame frame_of(const engine::Simulation& simulation, bool final) {
  const engine::LeesEdwardsBox& box = simulation.box();
  const std::uint64_t step = simulation.step_count();
  Frame frame;
  frame.step = step;
  frame.time = box.time(step);
  frame.strain = box.strain(step);
  frame.box = box.length();
  frame.offset = box.offset(step);
  frame.final = final;
  const engine::Particles& p = simulation.particles();
  frame.particles.x = p.x;
  frame.particles.y = p.y;
  frame.particles.vx = p.vx;
  frame.particles.vy = p.vy;
  frame.particles.omega = p.omega;
  frame.particles.fx.assign(p.size(), 0.0);
  frame.particles.fy.assign(p.size(), 0.0);
  frame.particles.torque.assign(p.size(), 0.0);
  frame.particles.radius = p.radius;  // empty for the seed's disks
  return frame;
}

}  // namespace spinshear::schema
