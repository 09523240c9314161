#pragma once
// The DEM core: Lees–Edwards box, contact laws of physics.md §2 and §12, body torque of §4
// and velocity Verlet of §5. A scene's effect set selects a specialised step at compile time,
// so an effect that is off costs no branch and no arithmetic in the hot loop.
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/collision.hpp"
#include "spinshear/engine/collision_tracker.hpp"
#include "spinshear/engine/contact_history.hpp"
#include "spinshear/engine/contact_sums.hpp"
#include "spinshear/engine/initial_state.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine {

namespace forces {
struct PairScratch;
}
namespace sizes {
struct KickFactors;
struct View;
}  // namespace sizes

/// Thrown when a run becomes unstable (overlap beyond the limit or a non-finite value).
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NumericalOptions {
  double skin = 0.3;  ///< Verlet skin [a]
  /// Threads of one run (a std::thread team); the results are bitwise the same for every count.
  unsigned threads = 1;
  /// Keeps the particles stored in the neighbour list's cell order, re-sorted at every list
  /// rebuild, so that the pair loop reads memory near what it has just read (docs/engine.md).
  /// Everything outside the engine sees the particles by id either way.
  bool cell_order = true;
  VectorPath vector = VectorPath::automatic;
  /// Each thread takes at least this many particles (a thread with fewer costs more in its
  /// barriers than it saves): N particles use at most N / particles_per_thread threads.
  std::size_t particles_per_thread = 2048;
  /// The threads a run of `particles` disks can use: N / particles_per_thread, at least 1.
  std::size_t useful_threads(std::size_t particles) const {
    return std::max<std::size_t>(1, particles / std::max<std::size_t>(1, particles_per_thread));
  }
};

/// Number of CPUs this process may run on (its affinity mask: a Slurm task's allocation, not
/// the machine's), at least 1.
std::size_t usable_cpus();

/// The exact engine state: restoring it continues bit for bit. Particles, pairs and
/// displacements are by particle id; `storage_ids` is the engine's storage order (the id at
/// each storage index), which fixes the order of the sums; empty means ids in order.
struct EngineState {
  std::uint64_t step = 0;
  Particles particles;
  std::vector<std::uint32_t> pair_first, pair_second;
  std::vector<double> peculiar_dx, peculiar_dy;
  std::vector<std::uint32_t> storage_ids;
  double max_peculiar_sq = 0;
  std::uint64_t list_build_step = 0, list_builds = 0;
  /// The contacts' memory (a law with history): pairs as indices of the pair list above.
  ContactHistoryState history;
  // Collision tracking (empty when off).
  bool tracking = false;
  std::vector<std::int32_t> pair_slot;
  std::vector<OpenCollision> open_collisions;
  std::vector<std::int32_t> free_slots;
};

class Simulation {
 public:
  /// Places the scene's N disks (physics.md §3) and starts from them.
  explicit Simulation(const Scene& scene, const NumericalOptions& options = {});
  /// Starts from given disks (a packing made elsewhere) instead of placing them: nothing is
  /// placed, so a packing too dense for random placement starts as it is. Their number must be
  /// the scene's N, and their radii (if any) the scene's sizes; their forces are recomputed.
  /// Throws SceneError otherwise.
  Simulation(const Scene& scene, const Particles& initial, const NumericalOptions& options = {});
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const Scene& scene() const { return scene_; }
  const EffectSet& effects() const { return effects_; }
  const LeesEdwardsBox& box() const { return box_; }
  /// The particles by id (the order of the initial state or of set_particles).
  const Particles& particles() const;
  /// The pair list over storage indices; `storage_ids()[k]` is the id at storage index k.
  const NeighbourList& neighbour_list() const { return list_; }
  const std::vector<std::uint32_t>& storage_ids() const { return id_; }
  /// The contacts' memory (a law with history), pair-indexed like the neighbour list.
  const ContactHistory& contact_history() const { return history_; }
  const PlacementReport& placement() const { return placement_; }
  std::uint64_t step_count() const { return step_; }
  double offset() const { return box_.offset(step_); }
  std::size_t size() const { return particles_.size(); }

  /// The threads of the following steps (results do not depend on it).
  void set_threads(unsigned threads);
  unsigned threads() const { return options_.threads; }
  VectorPath vector_path() const { return options_.vector; }

  /// Advances by `steps` plain steps.
  void advance(std::uint64_t steps);
  /// Advances one step whose force evaluation also sums the contact stress and friction
  /// power: the same forces the integrator uses.
  const ContactSums& advance_measured();
  const ContactSums& last_contact_sums() const { return sums_; }

  /// Collision tracking (physics.md §7) from the next step on; pairs already touching are
  /// not recorded. `sink` must outlive the tracking.
  void start_tracking(CollisionSink* sink);
  /// Ends tracking; collisions still going are handed over with complete = false.
  void stop_tracking();
  bool tracking() const { return tracker_.active(); }

  /// Recomputes the contact forces for the current state without stepping (diagnostics and
  /// tests): velocities as they are now, the contacts' memory read but not advanced.
  ContactSums evaluate_forces_now();

  double kinetic_energy() const;  ///< translational + rotational, lab frame
  /// The elastic energy of the current contacts by the law's own potential (the formula the
  /// measuring steps sum): the normal springs' at the current overlaps and the tangential
  /// springs' of the last force evaluation.
  double potential_energy() const { return (this->*potential_)(); }
  std::array<double, 2> momentum() const;

  /// Bytes held by the engine's arrays (particles, ids, pair list, threads, tracker): the
  /// memory of a run without its measurement.
  std::size_t memory_bytes() const;

  EngineState save_state() const;
  /// Restores a state saved from a simulation of the same scene; throws on a mismatch.
  /// A state saved while tracking needs the sink that receives the remaining collisions.
  void restore_state(const EngineState& state, CollisionSink* sink = nullptr);
  /// Replaces the state for tests: positions and velocities set by hand (the radii stay).
  void set_particles(const Particles& particles);

  // The kernels (engine/src/kernels.hpp), one instantiation per combination of effects.
  template <class Normal, class Sizes>
  void install_kernels_of();

 private:
  template <class Normal, class Sizes, class Tangential, class Torque, class Boundary,
            class Tracking>
  void install_kernels();
  template <class Law, class Torque, class Boundary, class Tracking, class Sizes, bool Measure>
  void step_impl();
  // Books: the force loop notes what the collisions' energy books need; a tracked step whose
  // sink declines them (CollisionSink::energy_books) runs the instantiation without.
  template <class Law, class Boundary, class Tracking, class Sizes, bool Measure, bool Update,
            bool Books = true>
  void evaluate_forces();
  template <class Law, class Sizes>
  void add_tracked_work();
  template <class Law, class Boundary, class Sizes>
  double potential_impl() const;
  template <class Law, class Torque, class Boundary, class Tracking, class Sizes, bool Books = true>
  void threaded_step();
  void check_options() const;
  void start();
  void select_kernels();
  void rebuild_list();
  void sort_into_cell_order();
  void update_sizes();
  /// The sizes as the kernels read them (storage order; nothing for the seed's disks).
  sizes::View size_view() const;
  /// What the collision tracker reads of the sizes and of the contacts' memory.
  CollisionTracker::ContactData tracked_data() const;
  template <class Law>
  const typename Law::Params& law_params() const {
    return *static_cast<const typename Law::Params*>(law_params_.get());
  }

  Scene scene_;
  EffectSet effects_;
  NumericalOptions options_;
  LeesEdwardsBox box_;
  Particles particles_;                ///< in storage order
  std::vector<std::uint32_t> id_;      ///< the id of the particle at each storage index
  mutable Particles particles_by_id_;  ///< what particles() returns, refreshed when stale
  mutable bool by_id_stale_ = true;
  NeighbourList list_;
  ContactHistory history_;
  PlacementReport placement_;
  std::uint64_t step_ = 0;
  ContactSums sums_;
  CollisionTracker tracker_;

  using StepFunction = void (Simulation::*)();
  StepFunction plain_step_ = nullptr, measured_step_ = nullptr, measured_forces_ = nullptr;
  double (Simulation::*potential_)() const = nullptr;
  std::shared_ptr<const void> law_params_;       ///< the installed law's Params
  std::vector<DissipatingContact> dissipating_;  ///< of the last measuring evaluation
  // The threaded pair loop: the particle ranges and their crossing pairs (force_loop.hpp).
  struct ThreadedForces;
  std::unique_ptr<ThreadedForces> threaded_;
  std::unique_ptr<forces::PairScratch> scratch_;      ///< the pair filter's flags (force_loop.hpp)
  std::unique_ptr<sizes::KickFactors> kick_factors_;  ///< Δt/2m_i, Δt/2I_i (several sizes)
  bool partition_stale_ = true;
};

}  // namespace spinshear::engine
