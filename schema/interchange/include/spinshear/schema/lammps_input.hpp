#pragma once
// The LAMMPS input script that runs a scene's contact laws on the disks of a data file
// (write_lammps_data): the one builder of the suites' LAMMPS checks and of the stress
// benchmark against LAMMPS (bench/lammps_stress.cpp).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "spinshear/engine/scene.hpp"

namespace spinshear::schema {

/// The restitution LAMMPS's `damping tsuji` takes to give the Hertz damping coefficient
/// `alpha` of physics.md §12: its polynomial in the restitution (Marshall 2009, eq. 53, as
/// pair_granular.cpp of LAMMPS 29 Sep 2021 has it) inverted by bisection.
double tsuji_restitution_for(double alpha);

/// The head of a script that reads `data_file` and integrates `scene`'s disks with its laws:
/// units, 2D, sphere atoms and a periodic box (tilted and deformed at γ̇ when the scene
/// shears), the pair style of its normal and tangential laws (Hooke or Hertz with the
/// tangential spring; Hertz with Tsuji's damping and Coulomb friction), the neighbour list,
/// the timestep, nve/sphere and enforce2d. The caller appends its outputs and `run`.
/// Throws std::invalid_argument for a pair of laws LAMMPS is not driven with here.
std::string lammps_input(const engine::Scene& scene, const std::string& data_file);

/// The thermo output of a sheared run's stresses every `interval` steps: step, the peculiar
/// temperature (temp/deform) and the pressure tensor's xx, yy and xy from it, to 17 digits.
std::string lammps_stress_thermo(std::uint64_t interval);

/// The rows of the thermo tables in LAMMPS's screen output `text`: the step and `columns`
/// values each.
std::vector<std::vector<double>> read_lammps_thermo(const std::string& text, std::size_t columns);

}  // namespace spinshear::schema
