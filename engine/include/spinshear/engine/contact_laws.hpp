#pragma once
// The registry of contact laws: every normal and tangential law the engine knows, as kernel
// types (for the compile-time step, engine/src/effects.hpp) and as descriptions (name,
// parameters with their ranges and units, history size) for validation and for the
// parameter registry outside the engine. A new law is one header in engine/laws/ and one
// entry in a list below (docs/engine.md, how to add a law).
#include <array>
#include <cstddef>
#include <span>
#include <string_view>

#include "spinshear/engine/laws/coulomb.hpp"
#include "spinshear/engine/laws/hertz.hpp"
#include "spinshear/engine/laws/hooke.hpp"
#include "spinshear/engine/laws/spring.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine {

/// A law as the outside sees it: what a scene names and what it takes.
struct LawDescription {
  std::string_view name;
  std::string_view help;
  std::span<const ParameterSpec* const> parameters;
  std::size_t history_size = 0;  ///< doubles of memory per contact
};

namespace laws {

template <class... Laws>
struct List {};

// Each kernel type says from the scene's effect set whether it is the one (the set is
// decided once, in effects_of).
struct Hooke : HookeNormal {
  static bool selected(const EffectSet& e) { return e.normal == name && !e.normal_damping; }
};
struct DampedHooke : DampedHookeNormal {
  static bool selected(const EffectSet& e) { return e.normal == name && e.normal_damping; }
};
struct Hertz : HertzNormal {
  static bool selected(const EffectSet& e) { return e.normal == name; }
};
struct Frictionless : NoFriction {
  static bool selected(const EffectSet& e) { return !e.friction; }
};
struct Capped : CappedCoulomb {
  static bool selected(const EffectSet& e) { return e.tangential == name && !e.sign_rule; }
};
struct Sign : SignCoulomb {
  static bool selected(const EffectSet& e) { return e.tangential == name && e.sign_rule; }
};
struct Spring : SpringFriction {
  static bool selected(const EffectSet& e) { return e.tangential == name; }
};

/// The kernel families: the first type whose `selected` holds is compiled into the step.
using Normal = List<Hooke, DampedHooke, Hertz>;
using Tangential = List<Frictionless, Capped, Sign, Spring>;

inline constexpr std::array<LawDescription, 2> kNormal = {{
    {HookeNormal::name, "linear spring κ l, with a linear dashpot for e < 1 (the seed)",
     HookeNormal::parameters, 0},
    {HertzNormal::name, "Hertz k_n √(R l) l with Tsuji's viscoelastic dashpot for e < 1",
     HertzNormal::parameters, 0},
}};
inline constexpr std::array<LawDescription, 2> kTangential = {{
    {CappedCoulomb::name, "kinetic Coulomb friction without memory (the seed; rule: friction)",
     CappedCoulomb::parameters, CappedCoulomb::history_size},
    {SpringFriction::name,
     "Cundall–Strack spring κ_t with history, capped at μ F_n (LAMMPS gran/hooke/history)",
     SpringFriction::parameters, SpringFriction::history_size},
}};

}  // namespace laws

inline std::span<const LawDescription> normal_laws() {
  return laws::kNormal;
}
inline std::span<const LawDescription> tangential_laws() {
  return laws::kTangential;
}
/// The description of the law of that name in the list, or nullptr.
inline const LawDescription* find_law(std::span<const LawDescription> list, std::string_view name) {
  for (const LawDescription& law : list)
    if (law.name == name) return &law;
  return nullptr;
}

}  // namespace spinshear::engine
