#include "spinshear/engine/contact_history.hpp"

#include <algorithm>
#include <stdexcept>

namespace spinshear::engine {

namespace {
std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
  return a < b ? (static_cast<std::uint64_t>(a) << 32) | b
               : (static_cast<std::uint64_t>(b) << 32) | a;
}
}  // namespace

void ContactHistory::reset(std::size_t width, std::size_t energy_slot, std::size_t pairs,
                           unsigned odd_slots) {
  width_ = width;
  energy_slot_ = energy_slot;
  odd_slots_ = odd_slots;
  values_.assign(width * pairs, 0.0);
  touching_.clear();
}

double ContactHistory::end_step(const std::uint8_t* flags, const std::uint32_t* touching,
                                std::size_t count) {
  const std::size_t begin = 0;
  return end_step(flags, touching, &begin, &count, 1);
}

double ContactHistory::end_step(const std::uint8_t* flags, const std::uint32_t* touching,
                                const std::size_t* begin, const std::size_t* count,
                                std::size_t stretches) {
  if (width_ == 0) return 0.0;
  double lost = 0.0;
  for (std::uint32_t p : touching_)
    if (!flags[p]) {  // its contact ended at this step
      double* memory = values_.data() + static_cast<std::size_t>(p) * width_;
      lost += memory[energy_slot_];
      std::fill(memory, memory + width_, 0.0);
    }
  next_.clear();
  for (std::size_t s = 0; s < stretches; ++s)
    next_.insert(next_.end(), touching + begin[s], touching + begin[s] + count[s]);
  touching_.swap(next_);
  return lost;
}

ContactHistory::Carried ContactHistory::take(const NeighbourList& list,
                                             const std::vector<std::uint32_t>& id) const {
  Carried carried;
  if (width_ == 0) return carried;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
  order.reserve(touching_.size());
  for (std::uint32_t p : touching_)
    order.emplace_back(pair_key(id[list.first()[p]], id[list.second()[p]]), p);
  std::sort(order.begin(), order.end());
  carried.in_contact.assign(id.size(), 0);
  for (const auto& [key, p] : order) {
    carried.keys.push_back(key);
    carried.lower_first.push_back(id[list.first()[p]] < id[list.second()[p]]);
    const double* memory = values_.data() + static_cast<std::size_t>(p) * width_;
    carried.values.insert(carried.values.end(), memory, memory + width_);
    carried.in_contact[key >> 32] = 1;
  }
  return carried;
}

// Only pairs whose lower id has a contact can carry memory; those few are looked up.
void ContactHistory::carry_over(const Carried& carried, const NeighbourList& list,
                                const std::vector<std::uint32_t>& id) {
  if (width_ == 0) return;
  values_.assign(width_ * list.pair_count(), 0.0);
  touching_.clear();
  if (carried.keys.empty()) return;
  const std::vector<std::uint32_t>& first = list.first();
  const std::vector<std::uint32_t>& second = list.second();
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    const std::uint32_t a = id[first[p]], b = id[second[p]];
    if (!carried.in_contact[std::min(a, b)]) continue;
    const std::uint64_t key = pair_key(a, b);
    const auto it = std::lower_bound(carried.keys.begin(), carried.keys.end(), key);
    if (it == carried.keys.end() || *it != key) continue;
    const auto k = static_cast<std::size_t>(it - carried.keys.begin());
    double* memory = values_.data() + p * width_;
    std::copy_n(carried.values.begin() + static_cast<std::ptrdiff_t>(k * width_), width_, memory);
    if ((a < b) != (carried.lower_first[k] != 0))  // listed the other way round now
      for (std::size_t slot = 0; slot < width_; ++slot)
        if (odd_slots_ & (1u << slot)) memory[slot] = -memory[slot];
    touching_.push_back(static_cast<std::uint32_t>(p));
  }
  // The list holds every pair closer than r_i + r_j + skin: a pair in contact cannot be lost.
  if (touching_.size() != carried.keys.size())
    throw std::logic_error("neighbour-list rebuild lost the memory of a contact");
}

ContactHistoryState ContactHistory::state() const {
  ContactHistoryState state;
  if (width_ == 0) return state;
  state.pairs = touching_;
  for (std::uint32_t p : touching_) {
    const double* memory = values_.data() + static_cast<std::size_t>(p) * width_;
    state.values.insert(state.values.end(), memory, memory + width_);
  }
  return state;
}

void ContactHistory::restore(const ContactHistoryState& state, std::size_t pair_count) {
  if (state.values.size() != state.pairs.size() * width_ || (width_ == 0 && !state.pairs.empty()))
    throw std::invalid_argument("engine state has contact memory of another size");
  for (std::size_t k = 0; k < state.pairs.size(); ++k)
    if (state.pairs[k] >= pair_count || (k > 0 && state.pairs[k] <= state.pairs[k - 1]))
      throw std::invalid_argument("engine state has contact memory of a pair out of range");
  values_.assign(width_ * pair_count, 0.0);
  touching_ = state.pairs;
  for (std::size_t k = 0; k < state.pairs.size(); ++k)
    std::copy_n(state.values.begin() + static_cast<std::ptrdiff_t>(k * width_), width_,
                values_.begin() + static_cast<std::ptrdiff_t>(state.pairs[k] * width_));
}

}  // namespace spinshear::engine
