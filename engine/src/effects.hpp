#pragma once
// The effects of a step as policy types, and the generated product of them (docs/architecture.md:
// an effect that is off costs nothing). Each family is a `Choice` of types; each type says from the
// scene whether it applies (`selected`); `dispatch` walks the families and instantiates the kernel
// for the first type of each that applies. A new effect is a new type in a family.
#include <cstddef>
#include <stdexcept>

#include "spinshear/engine/contact_law.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine::effects {

/// What decides the kernels: the scene and whether collisions are tracked.
struct Selection {
  const Scene& scene;
  bool tracking = false;
};

// Normal laws.
struct Elastic : HookeNormal {
  static bool selected(const Selection& s) { return s.scene.restitution == 1.0; }
};
struct Damped : DampedHookeNormal {
  static bool selected(const Selection&) { return true; }
};

// Tangential laws.
struct Frictionless : NoFriction {
  static bool selected(const Selection& s) { return !(s.scene.mu > 0.0); }
};
struct Capped : CappedCoulomb {
  static bool selected(const Selection& s) { return s.scene.friction == FrictionRule::capped; }
};
struct Sign : SignCoulomb {
  static bool selected(const Selection&) { return true; }
};

// Body torque −I τ̃ ẑ (physics.md §4).
struct NoBodyTorque {
  static constexpr bool active = false;
  static bool selected(const Selection& s) { return s.scene.tau == 0.0; }
};
struct BodyTorque {
  static constexpr bool active = true;
  static bool selected(const Selection&) { return true; }
};

// Boundaries (physics.md §3): plain periodic when γ̇ = 0.
struct Periodic {
  static constexpr bool sheared = false;
  static bool selected(const Selection& s) { return !(s.scene.gamma_dot > 0.0); }
};
struct LeesEdwards {
  static constexpr bool sheared = true;
  static bool selected(const Selection&) { return true; }
};

// Collision tracking (physics.md §7).
struct Untracked {
  static constexpr bool active = false;
  static bool selected(const Selection& s) { return !s.tracking; }
};
struct Tracked {
  static constexpr bool active = true;
  static bool selected(const Selection&) { return true; }
};

template <class... Options>
struct Choice {};

using NormalLaws = Choice<Elastic, Damped>;
using TangentialLaws = Choice<Frictionless, Capped, Sign>;
using BodyTorques = Choice<NoBodyTorque, BodyTorque>;
using Boundaries = Choice<Periodic, LeesEdwards>;
using Tracking = Choice<Untracked, Tracked>;

/// Calls `f.template operator()<T1, ..., Tn>()` with, from each family, the first type that
/// is selected: every combination is instantiated, none is written out.
template <class... Chosen, class F>
void dispatch(const Selection&, F& f) {
  f.template operator()<Chosen...>();
}

template <class... Chosen, class F, class... Options, class... Families>
void dispatch(const Selection& s, F& f, Choice<Options...>, Families... rest) {
  const bool found =
      ((Options::selected(s) ? (dispatch<Chosen..., Options>(s, f, rest...), true) : false) || ...);
  if (!found) throw std::logic_error("no kernel for this scene's effects");
}

}  // namespace spinshear::engine::effects
