#pragma once
// Collision records of physics.md §7, handed by the engine to an abstract sink so the
// engine is tested without a database and the store without physics.
#include <cstdint>

namespace spinshear::engine {

/// Relative contact kinematics of a pair: unit normal k (from i to j) and the normal and
/// tangential components of ξ = (c_i − c_j) + (r_i ω_i + r_j ω_j) t, t = ẑ × k.
struct ContactKinematics {
  double kx = 0, ky = 0;
  double xi_n = 0, xi_t = 0;
};

struct CollisionRecord {
  std::uint32_t i = 0, j = 0;      ///< particle indices, i < j
  std::uint64_t first_step = 0;    ///< first overlapping step
  std::uint64_t last_step = 0;     ///< last overlapping step
  ContactKinematics pre;           ///< at first_step, as that step's force evaluation sees it
  ContactKinematics post;          ///< at last_step + 1, the first step with l = 0 again
  double max_overlap = 0;          ///< max over the collision of l = r_i + r_j − |d|
  std::uint32_t interference = 0;  ///< n_int: max distinct other particles touching i or j
  bool complete = true;            ///< false: the run ended during the collision (no post)
  /// The collision's own energy books (physics.md §12), summed over its steps as the engine
  /// sums D and D_n: the work of the tangential force, which with a spring includes the energy
  /// the spring still held at the end (lost when the contact ends), and of the normal dashpot.
  double friction_work = 0;
  double normal_work = 0;
  double spring_energy = 0;  ///< ½ κ_t s² at the collision's last step (spring law)
};

/// A collision in progress, as the engine tracks it (part of the exact state).
struct OpenCollision {
  std::uint32_t i = 0, j = 0;
  std::uint64_t first_step = 0;
  ContactKinematics pre;
  double max_overlap = 0;
  std::uint32_t interference = 0;
  bool ignored = false;  ///< already touching when tracking began: never recorded
  double friction_work = 0, normal_work = 0;  ///< the books so far
};

class CollisionSink {
 public:
  virtual ~CollisionSink() = default;
  virtual void on_collision(const CollisionRecord& record) = 0;
  /// Whether the records carry their energy books. They cost a note of every touching pair in
  /// the force loop and a pass over the open collisions after each step's last kick (physics.md
  /// §12); a sink that answers false gets NaN in friction_work and normal_work, and the
  /// dynamics are the same to the bit.
  virtual bool energy_books() const { return true; }
};

}  // namespace spinshear::engine
