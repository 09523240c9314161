#pragma once
// Collision tracking of physics.md §7: which pairs begin and end a collision at each step,
// their pre and post kinematics, deepest overlap and interference number n_int.
//
// What changes at every step is kept by listed pair, so that nothing per step is looked up:
// the force loop notes the pairs in contact and raises each one's deepest overlap in place
// (`PairBooks`, pairs in ascending order), the work of the step is added in place after the
// last kick, and the collisions that begin or end are the pairs whose touch flag (the pair
// filter's, force_loop.hpp) differs from the last step's: a pass of 8 flags a word, without a
// look-up per open collision. The rest of an open collision (its pair, first step, pre
// kinematics, n_int) is kept by slot and touched only when it begins, ends or meets others.
//
// The particles may be stored in any order (the engine keeps them in cell order): `id` maps a
// storage index to the particle's id, and collisions, contacts and records use ids only.
#include <cstdint>
#include <utility>
#include <vector>

#include "spinshear/engine/box.hpp"
#include "spinshear/engine/collision.hpp"
#include "spinshear/engine/contact_sums.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "spinshear/engine/particles.hpp"

namespace spinshear::engine {

/// The books of an open collision that change at every step, kept by listed pair.
struct PairBooks {
  double max_overlap = 0;  ///< the deepest overlap so far
  double friction_work = 0, normal_work = 0;
};

/// What the tracker needs of the disks and of the contacts' memory: the radii (nullptr: all
/// a) and the history (nullptr: none) with its width and the slot of the spring's energy.
struct TrackedContactData {
  const double* radius = nullptr;
  const double* history = nullptr;
  std::size_t history_width = 0, energy_slot = 0;
};

class CollisionTracker {
 public:
  bool active() const { return sink_ != nullptr; }
  CollisionSink* sink() const { return sink_; }
  /// The sink's CollisionSink::energy_books(), taken when tracking starts or is restored.
  bool energy_books() const { return energy_books_; }

  /// Tracking from the next step on; pairs touching now are followed without a record.
  void start(CollisionSink* sink, const NeighbourList& list, const Particles& p,
             const std::vector<std::uint32_t>& id, const LeesEdwardsBox& box, std::uint64_t step,
             const double* radius = nullptr);
  /// Hands the collisions still going to the sink with complete = false and ends tracking.
  void stop(std::uint64_t step, const double* history = nullptr, std::size_t history_width = 0,
            std::size_t energy_slot = 0);

  /// The force loop's scratch: room for every listed pair (and their dissipative forces when
  /// `books`: the law does work).
  void begin_step(std::size_t pair_count, bool books) {
    touching_pairs_.resize(pair_count);
    if (books) touching_contacts_.resize(pair_count);
  }
  std::uint32_t* touching_pairs() { return touching_pairs_.data(); }
  DissipatingContact* touching_contacts() { return touching_contacts_.data(); }
  /// The books of the collision open on each listed pair (zeros where none is): the force loop
  /// raises the deepest overlap of each touching pair here.
  PairBooks* pair_books() { return books_.data(); }
  using ContactData = TrackedContactData;
  /// Opens and closes the collisions of this step: `count` touching pairs were noted, and
  /// `touch_flags` (one 0 or 1 per listed pair) says which pairs touch.
  void end_step(std::size_t count, const std::uint8_t* touch_flags, const NeighbourList& list,
                const Particles& p, const std::vector<std::uint32_t>& id, const LeesEdwardsBox& box,
                std::uint64_t step, const ContactData& data = {});
  /// The touching pairs of the last end_step: the collision of the k-th takes the work its
  /// contact's friction and dashpot did in this step (after the step's last kick).
  std::size_t touching_count() const { return touching_count_; }
  /// A law without friction (or without a dashpot) adds nothing to that book: +0.0 would leave
  /// it as it is, so it is not added.
  template <bool Friction, bool Damping>
  void add_work(std::size_t k, double friction_work, double normal_work) {
    PairBooks& books = books_[touching_pairs_[k]];
    if constexpr (Friction) books.friction_work += friction_work;
    if constexpr (Damping) books.normal_work += normal_work;
  }

  /// Around a rebuild of the pair list: the open collisions by particle pair, then carried
  /// over to the new pair indices (keys: the particle ids, lower first).
  std::vector<std::pair<std::uint64_t, std::int32_t>> open_by_pair();
  void carry_over(const std::vector<std::pair<std::uint64_t, std::int32_t>>& open,
                  const NeighbourList& list, const std::vector<std::uint32_t>& id);

  // Exact state (checkpoints).
  const std::vector<std::int32_t>& pair_slot() const { return pair_slot_; }
  /// The open collisions by slot, with their books.
  std::vector<OpenCollision> open_collisions() const;
  const std::vector<std::int32_t>& free_slots() const { return free_slots_; }
  void restore(CollisionSink* sink, std::vector<std::int32_t> pair_slot,
               std::vector<OpenCollision> slots, std::vector<std::int32_t> free_slots,
               const NeighbourList& list, const std::vector<std::uint32_t>& id);
  void clear();
  /// Bytes held by the tracker's arrays.
  std::size_t memory_bytes() const;

 private:
  std::int32_t open_collision(const OpenCollision& collision, std::uint32_t pair);
  std::size_t find_events(const std::uint8_t* touch_flags);
  /// Writes the books of each open collision into its slot of `slots` (before slots are read).
  void write_books(std::vector<OpenCollision>& slots) const;
  /// The books and touch flags by listed pair, from the slots and pair_slot_.
  void books_from_slots();
  void handle_events(std::size_t count, const NeighbourList& list, const Particles& p,
                     const std::vector<std::uint32_t>& id, const LeesEdwardsBox& box,
                     std::uint64_t step, const ContactData& data);
  void close_collision(std::int32_t slot, const ContactKinematics& post, bool complete,
                       std::uint64_t step, double spring_energy);
  void add_contact(std::uint32_t i, std::uint32_t j, std::int32_t slot);
  void remove_contact(std::uint32_t i, std::uint32_t j);
  void mark_changed(std::uint32_t particle);
  void update_interference();
  void reset_contacts(std::size_t particles);

  CollisionSink* sink_ = nullptr;
  bool energy_books_ = true;
  // A slot per open collision, linked from the pair list.
  std::vector<std::int32_t> pair_slot_;
  std::vector<OpenCollision> slots_;
  std::vector<std::int32_t> free_slots_;
  static constexpr std::uint32_t kNoPair = ~std::uint32_t{0};
  std::vector<std::uint32_t> slot_pair_;    ///< pair index of each open slot; kNoPair when free
  std::vector<PairBooks> books_;            ///< per listed pair: the open collision's books
  std::vector<std::uint8_t> was_touching_;  ///< per listed pair: touched at the last step
  static constexpr std::uint32_t kMaxContacts = 16;
  std::vector<std::uint8_t> contact_count_;     ///< contacts of each particle
  std::vector<std::uint32_t> contact_partner_;  ///< kMaxContacts partners per particle
  std::vector<std::int32_t> contact_slot_;      ///< the open collision of each contact
  std::vector<std::uint8_t> contacts_changed_;  ///< contacts opened or closed this step
  std::vector<std::uint32_t> changed_particles_;
  std::vector<std::uint32_t> events_;                  ///< pairs whose collision begins or ends
  std::vector<std::uint32_t> touching_pairs_;          ///< pairs in contact at this step's forces
  std::vector<DissipatingContact> touching_contacts_;  ///< and their dissipative forces
  std::size_t touching_count_ = 0;
};

}  // namespace spinshear::engine
