#pragma once
// The file formats other programs read: LAMMPS data and dump files and extended XYZ (OVITO,
// ASE), written from one state of a run, and LAMMPS data files of disks read back as the
// initial state of a run. Only engine types go in and out: the particles, the box side and
// the Lees–Edwards offset (physics.md §3).
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <stdexcept>
#include <string>

#include "spinshear/engine/particles.hpp"

namespace spinshear::engine {
class Simulation;
}  // namespace spinshear::engine

namespace spinshear::schema {

/// One state of a run: what a row of the snapshots table holds and what a file gets.
struct Frame {
  std::uint64_t step = 0;
  double time = 0;              ///< [t_col]
  double strain = 0;            ///< γ̇ t
  double box = 0;               ///< L [a]
  double offset = 0;            ///< Lees–Edwards Δ in [0, L) [a]
  bool final = false;           ///< the final state of a complete run
  engine::Particles particles;  ///< x, y in [0, L), vx, vy, omega (forces are not kept)
};

/// The state of `simulation` now, as a frame (forces are not kept).
Frame frame_of(const engine::Simulation& simulation, bool final = false);

/// LAMMPS's atom_style sphere gives an atom the mass ρ·(4/3)π r³ even with `dimension 2`;
/// this is the density whose product with (4/3)π·1³, computed as LAMMPS does, is exactly 1.
double lammps_unit_mass_density();
/// The density that gives a disk of radius r the mass r² of physics.md §12: ρ·(4/3)π r³,
/// computed as LAMMPS does, is r² (to the last bit where a double allows it).
double lammps_mass_density(double radius);

/// The xy tilt of the triclinic LAMMPS box that is the Lees–Edwards box at offset Δ: the
/// image above is displaced by Δ, or equally by Δ − L, so the tilt is Δ folded into
/// [−L/2, L/2) (LAMMPS refuses a tilt beyond half the box).
double lammps_tilt(double offset, double length);

/// x moved by a multiple of L (an image of the same particle, since x is periodic) into the
/// tilted cell: 0 ≤ x − tilt·y/L < L for y in [0, L).
double position_in_tilted_cell(double x, double y, double tilt, double length);

/// A LAMMPS data file, `atom_style sphere`: each disk's diameter 2 r_i and the density that
/// gives it the mass r_i² (lammps_mass_density), the tilt
/// line when Δ ≠ 0 (else an orthogonal box, which LAMMPS reads without rounding), positions
/// in the tilted cell, and a Velocities section with vx vy and omegaz. `title` is its first
/// line. Doubles carry 17 significant digits, so a reader gets the same bits.
void write_lammps_data(std::ostream& out, const Frame& frame, const std::string& title);

/// One frame of a LAMMPS text dump (`dump custom` layout, read by OVITO and `read_dump`):
/// columns id type x y z vx vy vz omegaz radius mass; a triclinic header with the tilt when
/// `triclinic` (give it for every frame of a sheared run, so the header is the same in all).
void write_lammps_dump(std::ostream& out, const Frame& frame, bool triclinic);

/// One frame of extended XYZ: Lattice="L 0 0 tilt L 0 0 0 2" with Origin="0 0 -1" (the disks
/// at z = 0 in the middle of a 2a slab), pbc="T T F", Properties species, pos, velo,
/// radius, omegaz and mass; step, time, strain and the offset in the comment line.
void write_extxyz(std::ostream& out, const Frame& frame);

/// Thrown for a file that cannot be read as a packing of disks; what() names the file, the
/// line where it applies, and what does not fit.
class InterchangeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A packing read from a LAMMPS data file.
struct ImportedPacking {
  engine::Particles particles;  ///< sorted by atom id; x, y in [0, L)
  double box = 0;               ///< L [a]
  bool has_velocities = false;  ///< a Velocities section was present (else all zero)
  std::string hash;             ///< 16 hex digits of a 64-bit FNV-1a hash of the file's bytes
};

/// Reads a LAMMPS data file of spinshear's disks: `atom_style sphere` (Atoms # sphere, or 7 or
/// 10 columns), every diameter 2a, a square box (xhi − xlo = yhi − ylo), no tilt, every z,
/// vz, ωx and ωy zero, no two disks overlapping by more than `overlap_tolerance` [a] (by
/// default the overlap at which a run counts as unstable, RunProtocol::overlap_limit).
/// Positions are taken relative to (xlo, ylo) and wrapped into [0, L) (image flags are
/// ignored); the density is not used (spinshear's disks have m = 1). Throws
/// InterchangeError naming the file, line and what does not fit.
ImportedPacking read_lammps_data(const std::filesystem::path& file,
                                 double overlap_tolerance = 0.25);

}  // namespace spinshear::schema
