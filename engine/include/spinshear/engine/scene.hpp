#pragma once
// A scene: every physical and numerical parameter of one run (physics.md §1, §12).
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "spinshear/engine/parameter_spec.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/size_distribution.hpp"

namespace spinshear::engine {

/// Friction law of physics.md §2: the consistent discretisation (default) or the raw sign law.
enum class FrictionRule { capped, sign };

std::string to_string(FrictionRule rule);
FrictionRule friction_rule_from_string(const std::string& name);  // throws SceneError

/// Thrown for an invalid scene; `key` names the parameter, `what()` says the allowed range.
class SceneError : public std::invalid_argument {
 public:
  SceneError(std::string key, const std::string& message)
      : std::invalid_argument(message), key_(std::move(key)) {}
  const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

inline constexpr double kClosePacking = 0.9068996821171089;  // π/(2√3)
inline constexpr double kDenseWarning = 0.85;

struct Scene {
  double nu = 0.7;          ///< requested area fraction ν
  double mu = 0.3;          ///< friction coefficient μ
  double gamma_dot = 1e-3;  ///< shear rate γ̇ [1/t_col]
  double tau = 0.0;         ///< external torque τ̃ (angular acceleration) [1/t_col²]
  double box = 200.0;       ///< box side L [a]
  double dt = 0.01;         ///< time step Δt [t_col]
  std::uint64_t seed = 1;
  FrictionRule friction = FrictionRule::capped;
  /// Standard deviation of each initial peculiar velocity component [a/t_col];
  /// negative means the default: a·γ̇ when sheared, 0.01 otherwise.
  double velocity_noise = -1.0;
  /// Normal restitution coefficient e in (0, 1] of the normal law's dashpot (docs/engine.md);
  /// 1 is the undamped law of physics.md §2.
  double restitution = 1.0;
  /// The normal contact law by name: "hooke" (the seed) or "hertz" (contact_laws.hpp).
  std::string normal = "hooke";
  /// The tangential contact law by name: "coulomb" (the seed) or "spring" (Cundall–Strack).
  std::string tangential = "coulomb";
  /// κ_t/κ_n of the tangential spring (tangential = "spring").
  double tangential_stiffness = 2.0 / 7.0;
  /// Disk sizes (physics.md §12); monodisperse radius a by default.
  SizeDistribution sizes{};

  /// N = round(ν L² / (π ⟨r²⟩)), with ⟨r²⟩ = a² for the seed's disks.
  std::uint64_t particle_count() const;
  /// ν realised by the N disks: Σ π r_i² / L².
  double realised_nu() const;
  double effective_velocity_noise() const;
  /// The radius of the largest disk [a].
  double max_radius() const { return sizes.max_radius(particle_count()); }
};

/// The declared ranges of the scene's own parameters (the laws declare theirs,
/// contact_laws.hpp; the sizes theirs, size_distribution.hpp).
namespace scene_parameters {
inline constexpr ParameterSpec nu{
    "nu", "", 0.7, Bound{0.0, true}, Bound{kClosePacking, true}, "area fraction ν"};
inline constexpr ParameterSpec gamma_dot{"gamma_dot",       "1/t_col",    1e-3,
                                         Bound{0.0, false}, std::nullopt, "shear rate γ̇"};
inline constexpr ParameterSpec tau{"tau",        "1/t_col^2",  0.0,
                                   std::nullopt, std::nullopt, "external torque τ̃"};
inline constexpr ParameterSpec box{"box",        "a",         200.0, Bound{8.0, false},
                                   std::nullopt, "box side L"};
inline constexpr ParameterSpec dt{"dt",          "t_col", 0.01, Bound{0.0, true}, Bound{0.2, true},
                                  "time step Δt"};
inline constexpr ParameterSpec velocity_noise{
    "velocity_noise",
    "a/t_col",
    0.0,
    Bound{0.0, false},
    std::nullopt,
    "standard deviation of each initial peculiar velocity component"};
}  // namespace scene_parameters

/// Throws SceneError naming the parameter and its allowed range (physics.md §1).
void validate(const Scene& scene);
/// True when ν is above the warning threshold (dense, slow to prepare, may crystallise).
bool is_dense(const Scene& scene);

/// Which effects a scene calls for, decided here and nowhere else; each one selects code at
/// compile time (engine/src/effects.hpp maps these flags to the kernel's types).
struct EffectSet {
  std::string_view normal = "hooke";        ///< the normal law's name (contact_laws.hpp)
  std::string_view tangential = "coulomb";  ///< the tangential law's name
  bool friction = true;                     ///< μ > 0
  bool sign_rule = false;       ///< the raw sign law instead of the capped rule (coulomb)
  bool normal_damping = false;  ///< e < 1
  bool torque = false;          ///< τ̃ ≠ 0
  bool shear = true;            ///< γ̇ > 0
  bool sizes = false;           ///< disks of more than one radius
  bool track_collisions = false;
  bool pair_distribution = false;
};

EffectSet effects_of(const Scene& scene);

}  // namespace spinshear::engine
