#pragma once
// What a measuring force evaluation sums over the contacts (physics.md §6), and the vector
// width of the particle loops: the vocabulary the kernels share with the Simulation façade.
#include <array>
#include <cstdint>

namespace spinshear::engine {

/// A contact whose friction or dashpot does work, kept on measuring steps: its geometry at the
/// force evaluation and its dissipative forces (the energy books of physics.md §6).
struct DissipatingContact {
  std::uint32_t i, j;
  double kx, ky, image_dvx;
  double friction, damping;
};

/// Sums over contacts of one measuring force evaluation (physics.md §6, §12).
struct ContactSums {
  /// Σ_pairs F_i^{α→β} (x_j^α − x_j^β), row j, column i; divide by A for σ^(c)_ji.
  std::array<std::array<double, 2>, 2> stress_sum{};
  double friction_power_sum = 0;  ///< Σ |f| |ξ_t(n+½)|: the half-step estimate of D
  double friction_work_sum = 0;   ///< Σ f ξ_t(n+1): the power friction takes in the integrator
  double normal_work_sum = 0;     ///< Σ F_d ξ_n(n+1): the same for the normal dashpot
  /// Σ ΔU of the tangential springs over this step (the energy of a spring whose contact ended
  /// counted as lost): friction_work_sum − this / Δt is the power friction dissipates.
  double spring_energy_change = 0;
  double potential_energy = 0;  ///< Σ of the normal law's U(l) and the springs' ½ κ_t s²
  double max_overlap = 0;
  std::uint64_t contacts = 0;
};

/// The vector width of the particle loops (kicks, drift), chosen at run time; every path gives
/// the same results bit for bit (docs/engine.md, vector paths).
enum class VectorPath { automatic, baseline, avx2, avx512 };

/// Whether this CPU runs the path (automatic and baseline always).
bool vector_path_available(VectorPath path);
const char* vector_path_name(VectorPath path);
/// The path `automatic` stands for: the environment variable SPINSHEAR_VECTOR (baseline, avx2
/// or avx512) if set, else the widest this CPU has. Throws std::invalid_argument naming the
/// variable for an unknown value or a path this CPU lacks.
VectorPath resolve_vector_path(VectorPath path);

}  // namespace spinshear::engine
