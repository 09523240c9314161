#include "spinshear/engine/collision_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "spinshear/engine/contact_law.hpp"

namespace spinshear::engine {

namespace {
std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) {
  return (static_cast<std::uint64_t>(i) << 32) | j;
}

// A listed pair (storage indices) by its particles' ids, lower id first: collisions are kept
// and recorded by id, whatever the storage order of the particles.
struct IdPair {
  std::uint32_t i, j;
  bool swapped;  ///< the pair's first particle has the higher id
};
IdPair id_pair(const std::vector<std::uint32_t>& id, std::uint32_t first, std::uint32_t second) {
  const std::uint32_t a = id[first], b = id[second];
  return a < b ? IdPair{a, b, false} : IdPair{b, a, true};
}

void settle(OpenCollision& c, const PairBooks& books) {
  c.max_overlap = books.max_overlap;
  c.friction_work = books.friction_work;
  c.normal_work = books.normal_work;
}
}  // namespace

void CollisionTracker::start(CollisionSink* sink, const NeighbourList& list, const Particles& p,
                             const std::vector<std::uint32_t>& id, const LeesEdwardsBox& box,
                             std::uint64_t step, const double* radius) {
  if (sink == nullptr) throw std::invalid_argument("start_tracking needs a collision sink");
  if (sink_ != nullptr) stop(step);
  sink_ = sink;
  energy_books_ = sink->energy_books();
  reset_contacts(p.size());
  slots_.clear();
  slot_pair_.clear();
  free_slots_.clear();
  pair_slot_.assign(list.pair_count(), -1);
  // Pairs touching now began before tracking: follow them to their end without a record.
  const double delta = box.offset(step);
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const std::uint32_t i = list.first()[k], j = list.second()[k];
    const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
    const double contact = radius != nullptr ? radius[i] + radius[j] : kContactDistance;
    if (s.dx * s.dx + s.dy * s.dy < contact * contact) {
      const IdPair ids = id_pair(id, i, j);
      pair_slot_[k] = open_collision({ids.i, ids.j, step, {}, 0.0, 0, true, 0.0, 0.0},
                                     static_cast<std::uint32_t>(k));
      add_contact(ids.i, ids.j, pair_slot_[k]);
    }
  }
  books_from_slots();
  update_interference();
}

void CollisionTracker::stop(std::uint64_t step, const double* history, std::size_t width,
                            std::size_t energy_slot) {
  if (sink_ == nullptr) return;
  write_books(slots_);
  for (std::size_t k = 0; k < pair_slot_.size(); ++k)
    if (pair_slot_[k] >= 0)
      close_collision(pair_slot_[k], {}, false, step,
                      history != nullptr ? history[k * width + energy_slot] : 0.0);
  clear();
}

void CollisionTracker::clear() {
  pair_slot_.clear();
  slots_.clear();
  slot_pair_.clear();
  free_slots_.clear();
  books_.clear();
  was_touching_.clear();
  contact_partner_.clear();
  changed_particles_.clear();
  contact_count_.clear();
  contact_slot_.clear();
  contacts_changed_.clear();
  touching_count_ = 0;
  sink_ = nullptr;
}

std::vector<std::pair<std::uint64_t, std::int32_t>> CollisionTracker::open_by_pair() {
  write_books(slots_);
  std::vector<std::pair<std::uint64_t, std::int32_t>> open;
  for (std::size_t slot = 0; slot < slots_.size(); ++slot)
    if (slot_pair_[slot] != kNoPair)
      open.emplace_back(pair_key(slots_[slot].i, slots_[slot].j), static_cast<std::int32_t>(slot));
  std::sort(open.begin(), open.end());
  return open;
}

// Only pairs whose first particle has a contact can hold an open collision; those few are
// looked up among the open collisions.
void CollisionTracker::carry_over(const std::vector<std::pair<std::uint64_t, std::int32_t>>& open,
                                  const NeighbourList& list, const std::vector<std::uint32_t>& id) {
  pair_slot_.assign(list.pair_count(), -1);
  std::size_t carried = 0;
  for (std::size_t k = 0; k < pair_slot_.size() && carried < open.size(); ++k) {
    if (contact_count_[id[list.first()[k]]] == 0) continue;
    const IdPair ids = id_pair(id, list.first()[k], list.second()[k]);
    const std::uint64_t key = pair_key(ids.i, ids.j);
    const auto it = std::lower_bound(open.begin(), open.end(), std::pair{key, std::int32_t{-1}});
    if (it == open.end() || it->first != key) continue;
    pair_slot_[k] = it->second;
    slot_pair_[static_cast<std::size_t>(it->second)] = static_cast<std::uint32_t>(k);
    ++carried;
  }
  // The list holds every pair closer than 2a + skin, so a touching pair cannot be dropped.
  if (carried != open.size())
    throw std::logic_error("neighbour-list rebuild lost an open collision");
  books_from_slots();
}

// The books of the collision open on each listed pair, written into its slot of `slots`.
void CollisionTracker::write_books(std::vector<OpenCollision>& slots) const {
  for (std::size_t k = 0; k < pair_slot_.size(); ++k)
    if (pair_slot_[k] >= 0) settle(slots[static_cast<std::size_t>(pair_slot_[k])], books_[k]);
}

void CollisionTracker::books_from_slots() {
  books_.assign(pair_slot_.size(), PairBooks{});
  was_touching_.assign(pair_slot_.size(), 0);
  for (std::size_t k = 0; k < pair_slot_.size(); ++k)
    if (pair_slot_[k] >= 0) {
      const OpenCollision& c = slots_[static_cast<std::size_t>(pair_slot_[k])];
      books_[k] = {c.max_overlap, c.friction_work, c.normal_work};
      was_touching_[k] = 1;
    }
}

std::vector<OpenCollision> CollisionTracker::open_collisions() const {
  std::vector<OpenCollision> open = slots_;
  write_books(open);
  return open;
}

void CollisionTracker::restore(CollisionSink* sink, std::vector<std::int32_t> pair_slot,
                               std::vector<OpenCollision> slots,
                               std::vector<std::int32_t> free_slots, const NeighbourList& list,
                               const std::vector<std::uint32_t>& id) {
  sink_ = sink;
  energy_books_ = sink == nullptr || sink->energy_books();
  pair_slot_ = std::move(pair_slot);
  slots_ = std::move(slots);
  free_slots_ = std::move(free_slots);
  slot_pair_.assign(slots_.size(), kNoPair);
  for (std::size_t k = 0; k < pair_slot_.size(); ++k)
    if (pair_slot_[k] >= 0)
      slot_pair_[static_cast<std::size_t>(pair_slot_[k])] = static_cast<std::uint32_t>(k);
  books_from_slots();
  if (sink_ != nullptr) {
    // The contacts are exactly the open collisions: rebuild them (n_int is order-free).
    reset_contacts(id.size());
    for (std::size_t k = 0; k < pair_slot_.size(); ++k)
      if (pair_slot_[k] >= 0) {
        const IdPair ids = id_pair(id, list.first()[k], list.second()[k]);
        add_contact(ids.i, ids.j, pair_slot_[k]);
      }
    for (std::uint32_t particle : changed_particles_) contacts_changed_[particle] = 0;
    changed_particles_.clear();
  }
}

std::int32_t CollisionTracker::open_collision(const OpenCollision& collision, std::uint32_t pair) {
  std::int32_t slot;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
    slots_[static_cast<std::size_t>(slot)] = collision;
  } else {
    slot = static_cast<std::int32_t>(slots_.size());
    slots_.push_back(collision);
    slot_pair_.push_back(kNoPair);
  }
  slot_pair_[static_cast<std::size_t>(slot)] = pair;
  return slot;
}

void CollisionTracker::end_step(std::size_t count, const std::uint8_t* touch_flags,
                                const NeighbourList& list, const Particles& p,
                                const std::vector<std::uint32_t>& id, const LeesEdwardsBox& box,
                                std::uint64_t step, const ContactData& data) {
  touching_count_ = count;
  const std::size_t events = find_events(touch_flags);
  // In the order of the particle ids (lower first), so that the records of a step come in the
  // same order whatever the storage order of the particles.
  if (events > 1)
    std::sort(events_.begin(), events_.begin() + static_cast<std::ptrdiff_t>(events),
              [&](std::uint32_t a, std::uint32_t b) {
                const IdPair x = id_pair(id, list.first()[a], list.second()[a]);
                const IdPair y = id_pair(id, list.first()[b], list.second()[b]);
                return pair_key(x.i, x.j) < pair_key(y.i, y.j);
              });
  handle_events(events, list, p, id, box, step, data);
  update_interference();
}

// The collisions that begin or end at this step (§7): a pair that touches now and did not at
// the last step begins one; a pair that touched and does not now has reached its first step
// with l = 0 again, and its collision ends. At ν = 0.8 (917 disks, about 11 000 listed pairs)
// about two pairs a step change, so 64 flags are compared at a time (SSE2, every x86-64) and
// only a block that differs is read a word of eight flags at a time.
std::size_t CollisionTracker::find_events(const std::uint8_t* touch_flags) {
  const std::size_t pairs = was_touching_.size();
  events_.resize(pairs);
  std::uint8_t* const was = was_touching_.data();
  std::size_t count = 0, p = 0;
  auto scan_words = [&](std::size_t begin, std::size_t end) {
    for (std::size_t w = begin; w < end; w += 8) {
      std::uint64_t now, before;
      std::memcpy(&now, touch_flags + w, sizeof now);
      std::memcpy(&before, was + w, sizeof before);
      std::uint64_t changed = now ^ before;
      if (changed == 0) continue;
      std::memcpy(was + w, &now, sizeof now);
      for (; changed != 0; changed &= changed - 1)
        events_[count++] =
            static_cast<std::uint32_t>(w + static_cast<std::size_t>(__builtin_ctzll(changed)) / 8);
    }
  };
#if defined(__SSE2__)
  auto load = [](const std::uint8_t* at) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
  };
  for (; p + 64 <= pairs; p += 64) {
    __m128i same = _mm_cmpeq_epi8(load(touch_flags + p), load(was + p));
    for (std::size_t b = 16; b < 64; b += 16)
      same = _mm_and_si128(same, _mm_cmpeq_epi8(load(touch_flags + p + b), load(was + p + b)));
    if (_mm_movemask_epi8(same) != 0xFFFF) scan_words(p, p + 64);
  }
#endif
  const std::size_t words_end = p + (pairs - p) / 8 * 8;
  scan_words(p, words_end);
  for (p = words_end; p < pairs; ++p)
    if (touch_flags[p] != was[p]) {
      events_[count++] = static_cast<std::uint32_t>(p);
      was[p] = touch_flags[p];
    }
  return count;
}

void CollisionTracker::close_collision(std::int32_t slot, const ContactKinematics& post,
                                       bool complete, std::uint64_t step, double spring_energy) {
  const OpenCollision& c = slots_[static_cast<std::size_t>(slot)];
  if (!c.ignored && sink_ != nullptr) {
    CollisionRecord record;
    record.i = c.i;
    record.j = c.j;
    record.first_step = c.first_step;
    record.last_step = complete ? step - 1 : step;
    record.pre = c.pre;
    record.post = post;
    record.max_overlap = c.max_overlap;
    record.interference = c.interference;
    record.complete = complete;
    // Without the books, no pass added to them: not a zero of work but no value.
    const double unbooked = std::numeric_limits<double>::quiet_NaN();
    record.friction_work = energy_books_ ? c.friction_work : unbooked;
    record.normal_work = energy_books_ ? c.normal_work : unbooked;
    record.spring_energy = spring_energy;
    sink_->on_collision(record);
  }
  slot_pair_[static_cast<std::size_t>(slot)] = kNoPair;
  free_slots_.push_back(slot);
}

// Opens and closes the collisions found by the force loop, in id order (§7). The kinematics
// are recomputed exactly as the loop computed them: positions and velocities are unchanged.
// Kinematics are taken from i to j of the listed pair and turned to the lower id first: the
// negation of k is exact and ξ_n, ξ_t do not change when i and j swap.
void CollisionTracker::handle_events(std::size_t count, const NeighbourList& list,
                                     const Particles& p, const std::vector<std::uint32_t>& id,
                                     const LeesEdwardsBox& box, std::uint64_t step,
                                     const ContactData& data) {
  const double delta = box.offset(step);
  const double* radius = data.radius;
  for (std::size_t e = 0; e < count; ++e) {
    const std::uint32_t pair = events_[e];
    const std::uint32_t i = list.first()[pair], j = list.second()[pair];
    const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
    const double distance = std::sqrt(s.dx * s.dx + s.dy * s.dy);
    const double kx = s.dx / distance, ky = s.dy / distance;
    const double dvx = p.vx[j] - p.vx[i] + s.dvx, dvy = p.vy[j] - p.vy[i];
    const double spin = radius != nullptr ? radius[i] * p.omega[i] + radius[j] * p.omega[j]
                                          : kRadius * (p.omega[i] + p.omega[j]);
    const double contact = radius != nullptr ? radius[i] + radius[j] : kContactDistance;
    ContactKinematics kinematics{kx, ky, -(dvx * kx + dvy * ky), (dvx * ky - dvy * kx) + spin};
    const IdPair ids = id_pair(id, i, j);
    if (ids.swapped) {
      kinematics.kx = -kinematics.kx;
      kinematics.ky = -kinematics.ky;
    }
    std::int32_t& slot = pair_slot_[pair];
    PairBooks& books = books_[pair];
    if (slot >= 0) {
      settle(slots_[static_cast<std::size_t>(slot)], books);
      books = PairBooks{};
      remove_contact(ids.i, ids.j);
      const double spring_energy =
          data.history != nullptr
              ? data.history[static_cast<std::size_t>(pair) * data.history_width + data.energy_slot]
              : 0.0;
      close_collision(slot, kinematics, true, step, spring_energy);
      slot = -1;
    } else {
      // The first overlap as recomputed here, not the loop's raise of the books.
      books = PairBooks{contact - distance, 0.0, 0.0};
      slot = open_collision({ids.i, ids.j, step, kinematics, books.max_overlap, 0, false, 0.0, 0.0},
                            pair);
      add_contact(ids.i, ids.j, slot);
    }
  }
}

// The contacts of each particle, kept up to date at the opening and closing of collisions.
void CollisionTracker::add_contact(std::uint32_t i, std::uint32_t j, std::int32_t slot) {
  for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
    std::uint8_t& count = contact_count_[a];
    if (count < kMaxContacts) {
      contact_partner_[a * kMaxContacts + count] = b;
      contact_slot_[a * kMaxContacts + count] = slot;
      ++count;
    }
    mark_changed(a);
  }
}

void CollisionTracker::remove_contact(std::uint32_t i, std::uint32_t j) {
  for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
    std::uint8_t& count = contact_count_[a];
    for (std::uint32_t k = 0; k < count; ++k)
      if (contact_partner_[a * kMaxContacts + k] == b) {
        --count;
        contact_partner_[a * kMaxContacts + k] = contact_partner_[a * kMaxContacts + count];
        contact_slot_[a * kMaxContacts + k] = contact_slot_[a * kMaxContacts + count];
        break;
      }
    mark_changed(a);
  }
}

void CollisionTracker::mark_changed(std::uint32_t particle) {
  if (!contacts_changed_[particle]) {
    contacts_changed_[particle] = 1;
    changed_particles_.push_back(particle);
  }
}

// n_int (§7): distinct other particles touching i or j at a step, |N(i) ∪ N(j)| − 2,
// maximised over the collision. It can only change at a step where a contact of i or j opened
// or closed, so only the contacts of the particles whose contacts changed are recounted.
void CollisionTracker::update_interference() {
  for (std::uint32_t i : changed_particles_) {
    const std::uint32_t zi = contact_count_[i];
    for (std::uint32_t k = 0; k < zi; ++k) {
      const std::uint32_t j = contact_partner_[i * kMaxContacts + k];
      const std::uint32_t zj = contact_count_[j];
      std::uint32_t common = 0;
      for (std::uint32_t a = 0; a < zi; ++a)
        for (std::uint32_t b = 0; b < zj; ++b)
          common +=
              contact_partner_[i * kMaxContacts + a] == contact_partner_[j * kMaxContacts + b];
      auto& open = slots_[static_cast<std::size_t>(contact_slot_[i * kMaxContacts + k])];
      open.interference = std::max(open.interference, (zi - 1) + (zj - 1) - common);
    }
    contacts_changed_[i] = 0;
  }
  changed_particles_.clear();
}

std::size_t CollisionTracker::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(pair_slot_) + bytes(slots_) + bytes(free_slots_) + bytes(slot_pair_) +
         bytes(contact_count_) + bytes(contact_partner_) + bytes(contact_slot_) +
         bytes(contacts_changed_) + bytes(changed_particles_) + bytes(events_) +
         bytes(touching_pairs_) + bytes(books_) + bytes(was_touching_) + bytes(touching_contacts_);
}

void CollisionTracker::reset_contacts(std::size_t n) {
  contact_count_.assign(n, 0);
  contact_partner_.assign(n * kMaxContacts, 0);
  contact_slot_.assign(n * kMaxContacts, -1);
  contacts_changed_.assign(n, 0);
  changed_particles_.clear();
}

}  // namespace spinshear::engine
