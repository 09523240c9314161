#include "spinshear/schema/initial_state.hpp"

#include <cmath>
#include <stdexcept>

#include "spinshear/schema/lammps_files.hpp"

namespace spinshear::schema {

std::shared_ptr<const InitialState> load_initial_state(const std::filesystem::path& file,
                                                       double overlap_tolerance) {
  ImportedPacking packing = read_lammps_data(file, overlap_tolerance);
  auto state = std::make_shared<InitialState>();
  state->file = file.string();
  state->hash = packing.hash;
  state->box = packing.box;
  state->particles = std::move(packing.particles);
  state->has_velocities = packing.has_velocities;
  return state;
}

void start_from(RunSpec& spec, std::shared_ptr<const InitialState> initial) {
  const double n = static_cast<double>(initial->particles.size());
  spec.scene.box = initial->box;
  spec.scene.nu = n * M_PI * engine::kRadius * engine::kRadius / (initial->box * initial->box);
  // Disks of several sizes: their radii are the scene's sizes, and ν is Σ π r² / L².
  spec.scene.sizes = engine::given_sizes(initial->particles.radius);
  if (!spec.scene.sizes.monodisperse())
    spec.scene.nu = M_PI * engine::sum_square_radii(spec.scene.sizes, initial->particles.size()) /
                    (initial->box * initial->box);
  const std::string where = initial->file + ": ";
  if (!(initial->box >= 8.0 * engine::kRadius))
    throw engine::SceneError("initial", where + "the box side " + std::to_string(initial->box) +
                                            " is below 8a, the smallest box a scene allows");
  if (!(spec.scene.nu > 0.0 && spec.scene.nu < engine::kClosePacking))
    throw engine::SceneError(
        "initial",
        where + "its area fraction " + std::to_string(spec.scene.nu) + " is not in (0, 0.9069)");
  if (spec.scene.particle_count() != initial->particles.size())
    throw engine::SceneError("initial", where + "its " + std::to_string(initial->particles.size()) +
                                            " disks do not give back the same N");
  spec.initial = std::move(initial);
}

}  // namespace spinshear::schema
