#include "spinshear/schema/initial_state.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/parameters.hpp"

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
  // The file's box and density must be what a scene allows: the registry's ranges of box and nu.
  for (const auto& [name, value] : {std::pair{"box", spec.scene.box}, {"nu", spec.scene.nu}}) {
    const Parameter& p = *find_parameter(name);
    try {
      check_value(p, value);
    } catch (const engine::SceneError&) {
      throw engine::SceneError("initial", where + "it gives " + p.name + " = " + to_text(value) +
                                              ", but " + p.name + " must be " + p.allowed());
    }
  }
  if (spec.scene.particle_count() != initial->particles.size())
    throw engine::SceneError("initial", where + "its " + std::to_string(initial->particles.size()) +
                                            " disks do not give back the same N");
  spec.initial = std::move(initial);
}

}  // namespace spinshear::schema
