#pragma once
// The effects of a step as policy types, and the generated product of them (docs/architecture.md:
// an effect that is off costs nothing). Each family is a list of types; each type says from
// the scene's effect set (decided once, in effects_of) whether it applies; `dispatch` walks
// the families and instantiates the kernel for the first type of each that applies. A new
// effect is a new type in a family; a new contact law a new entry in contact_laws.hpp.
#include <cstddef>
#include <stdexcept>

#include "size_policy.hpp"
#include "spinshear/engine/contact_laws.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine::effects {

// Body torque −I τ̃ ẑ (physics.md §4).
struct NoBodyTorque {
  static constexpr bool active = false;
  static bool selected(const EffectSet& e) { return !e.torque; }
};
struct BodyTorque {
  static constexpr bool active = true;
  static bool selected(const EffectSet&) { return true; }
};

// Boundaries (physics.md §3): plain periodic when γ̇ = 0.
struct Periodic {
  static constexpr bool sheared = false;
  static bool selected(const EffectSet& e) { return !e.shear; }
};
struct LeesEdwards {
  static constexpr bool sheared = true;
  static bool selected(const EffectSet&) { return true; }
};

// Collision tracking (physics.md §7).
struct Untracked {
  static constexpr bool active = false;
  static bool selected(const EffectSet& e) { return !e.track_collisions; }
};
struct Tracked {
  static constexpr bool active = true;
  static bool selected(const EffectSet&) { return true; }
};

// Disk sizes (physics.md §12): the seed's equal disks, or each disk its own radius.
struct SeedSizes : sizes::Seed {
  static bool selected(const EffectSet& e) { return !e.sizes; }
};
struct DiskSizes : sizes::Disks {
  static bool selected(const EffectSet&) { return true; }
};

using BodyTorques = laws::List<NoBodyTorque, BodyTorque>;
using Boundaries = laws::List<Periodic, LeesEdwards>;
using Tracking = laws::List<Untracked, Tracked>;
using SizePolicies = laws::List<SeedSizes, DiskSizes>;

/// Calls `f.template operator()<T1, ..., Tn>()` with, from each family, the first type that
/// is selected: every combination is instantiated, none is written out.
template <class... Chosen, class F>
void dispatch(const EffectSet&, F& f) {
  f.template operator()<Chosen...>();
}

template <class... Chosen, class F, class... Options, class... Families>
void dispatch(const EffectSet& e, F& f, laws::List<Options...>, Families... rest) {
  const bool found =
      ((Options::selected(e) ? (dispatch<Chosen..., Options>(e, f, rest...), true) : false) || ...);
  if (!found) throw std::logic_error("no kernel for this scene's effects");
}

/// The slot of a tangential law's memory that holds its energy (0 when it keeps none).
template <class Tangential>
constexpr std::size_t energy_slot() {
  if constexpr (Tangential::history_size > 0)
    return Tangential::kEnergy;
  else
    return 0;
}

/// Which slots of its memory change sign when a pair's disks swap roles.
template <class Tangential>
constexpr unsigned odd_slots() {
  if constexpr (Tangential::history_size > 0)
    return Tangential::kOddUnderSwap;
  else
    return 0;
}

}  // namespace spinshear::engine::effects
