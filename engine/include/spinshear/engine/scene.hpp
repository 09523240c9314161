#pragma once
// A scene: every physical and numerical parameter of one run (physics.md §1).
#include <cstdint>
#include <stdexcept>
#include <string>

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

/// Reduced units: a = m = κ = 1 (physics.md §1).
inline constexpr double kRadius = 1.0;
inline constexpr double kMass = 1.0;
inline constexpr double kStiffness = 1.0;
inline constexpr double kInertiaFactor = 0.5;  // K: I = K m a²
inline constexpr double kInertia = kInertiaFactor * kMass * kRadius * kRadius;
inline constexpr double kClosePacking = 0.9068996821171089;  // π/(2√3)
inline constexpr double kDenseWarning = 0.85;

struct Scene {
  double nu = 0.7;          ///< requested area fraction ν
  double mu = 0.3;          ///< kinetic friction coefficient μ
  double gamma_dot = 1e-3;  ///< shear rate γ̇ [1/t_col]
  double tau = 0.0;         ///< external torque τ̃ (angular acceleration) [1/t_col²]
  double box = 200.0;       ///< box side L [a]
  double dt = 0.01;         ///< time step Δt [t_col]
  std::uint64_t seed = 1;
  FrictionRule friction = FrictionRule::capped;
  /// Standard deviation of each initial peculiar velocity component [a/t_col];
  /// negative means the default: a·γ̇ when sheared, 0.01 otherwise.
  double velocity_noise = -1.0;
  /// Normal restitution coefficient e in (0, 1] of a linear viscous dashpot beside the Hooke
  /// spring (docs/engine.md); 1 is the undamped law of physics.md §2.
  double restitution = 1.0;

  /// N = round(ν L² / (π a²)).
  std::uint64_t particle_count() const;
  /// ν realised by N disks: N π a² / L².
  double realised_nu() const;
  double effective_velocity_noise() const;
};

/// Throws SceneError naming the parameter and its allowed range (physics.md §1).
void validate(const Scene& scene);
/// True when ν is above the warning threshold (dense, slow to prepare, may crystallise).
bool is_dense(const Scene& scene);

/// Which effects a scene calls for; each one selects code at compile time (docs/architecture.md).
struct EffectSet {
  bool friction = true;
  bool normal_damping = false;
  bool torque = false;
  bool shear = true;
  bool track_collisions = false;
  bool pair_distribution = false;
};

EffectSet effects_of(const Scene& scene);

}  // namespace spinshear::engine
