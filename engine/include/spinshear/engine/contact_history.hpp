#pragma once
// The memory of the contacts, in the manner of LAMMPS's fix neigh/history: a contact law
// declares how many doubles it keeps per contact (its history size), and this one carrier
// keeps them for every listed pair, keyed by the pair's identity (the particle ids), so that
// they survive the rebuilds of the list, the re-sorting of the storage and checkpoints; a
// Lees–Edwards crossing changes the image of a pair, not the pair. A pair's memory is zero
// while it does not touch: it is zeroed exactly at the step its contact ends.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "spinshear/engine/neighbour_list.hpp"

namespace spinshear::engine {

/// The exact state of the carrier (checkpoints): the listed pairs in contact at the last step
/// (ascending pair indices of the list) and their memory, `width` doubles each.
struct ContactHistoryState {
  std::vector<std::uint32_t> pairs;
  std::vector<double> values;
};

class ContactHistory {
 public:
  /// `width` doubles per contact (0: no memory, the carrier does nothing); `energy_slot` the
  /// one that holds the energy a contact keeps (its loss is counted when the contact ends);
  /// `odd_slots` a bit for each slot that changes sign when the pair's disks swap roles (a
  /// vector from the first disk to the second: a rebuild may list the pair the other way).
  void reset(std::size_t width, std::size_t energy_slot, std::size_t pairs, unsigned odd_slots = 0);
  bool active() const { return width_ > 0; }
  std::size_t width() const { return width_; }
  /// The slot of each contact's memory that holds its energy.
  std::size_t energy_slot() const { return energy_slot_; }
  unsigned odd_slots() const { return odd_slots_; }
  /// The memory of listed pair p is values() + p * width().
  double* values() { return values_.data(); }
  const double* values() const { return values_.data(); }
  /// The pairs in contact at the last step, ascending.
  const std::vector<std::uint32_t>& touching() const { return touching_; }

  /// After a step's pair loop: `flags[p]` says whether listed pair p touches now, `touching`
  /// lists those pairs in ascending order (`count` of them). Zeroes the memory of the contacts
  /// that ended and returns the energy they held.
  double end_step(const std::uint8_t* flags, const std::uint32_t* touching, std::size_t count);
  /// end_step over the touching stretches of several ranges, each ascending and each after
  /// the one before: `stretches` pairs of (first, count) into `touching`.
  double end_step(const std::uint8_t* flags, const std::uint32_t* touching,
                  const std::size_t* begin, const std::size_t* count, std::size_t stretches);

  /// Around a rebuild of the list: the memory of the contacts by the pair's ids, then carried
  /// over to the new pair indices. `id` maps a storage index to its particle's id.
  struct Carried {
    std::vector<std::uint64_t> keys;  ///< lower id << 32 | higher id, ascending
    std::vector<double> values;
    std::vector<std::uint8_t> lower_first;  ///< the pair was listed lower id first
    std::vector<std::uint8_t> in_contact;   ///< by id
  };
  Carried take(const NeighbourList& list, const std::vector<std::uint32_t>& id) const;
  void carry_over(const Carried& carried, const NeighbourList& list,
                  const std::vector<std::uint32_t>& id);

  ContactHistoryState state() const;
  /// Restores a state for a list of `pair_count` pairs; throws std::invalid_argument when it
  /// does not fit (pairs out of range or not ascending, values of another width).
  void restore(const ContactHistoryState& state, std::size_t pair_count);
  std::size_t memory_bytes() const {
    return values_.capacity() * sizeof(double) + touching_.capacity() * sizeof(std::uint32_t);
  }

 private:
  std::size_t width_ = 0, energy_slot_ = 0;
  unsigned odd_slots_ = 0;
  std::vector<double> values_;
  std::vector<std::uint32_t> touching_, next_;
};

}  // namespace spinshear::engine
