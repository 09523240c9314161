#include "spinshear/engine/scene.hpp"

#include <cmath>
#include <sstream>

namespace spinshear::engine {

std::string to_string(FrictionRule rule) {
  return rule == FrictionRule::capped ? "capped" : "sign";
}

FrictionRule friction_rule_from_string(const std::string& name) {
  if (name == "capped") return FrictionRule::capped;
  if (name == "sign") return FrictionRule::sign;
  throw SceneError("friction", "friction must be 'capped' or 'sign', got '" + name + "'");
}

std::uint64_t Scene::particle_count() const {
  return static_cast<std::uint64_t>(std::llround(nu * box * box / (M_PI * kRadius * kRadius)));
}

double Scene::realised_nu() const {
  return static_cast<double>(particle_count()) * M_PI * kRadius * kRadius / (box * box);
}

double Scene::effective_velocity_noise() const {
  if (velocity_noise >= 0.0) return velocity_noise;
  return gamma_dot > 0.0 ? kRadius * gamma_dot : 0.01;
}

namespace {
std::string format(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

void require(bool ok, const char* key, const std::string& range, double value) {
  if (!ok) throw SceneError(key, std::string(key) + " must be " + range + ", got " + format(value));
}
}  // namespace

void validate(const Scene& s) {
  require(std::isfinite(s.nu) && s.nu > 0.0 && s.nu < kClosePacking, "nu",
          "in (0, 0.9069) (below hexagonal close packing)", s.nu);
  require(std::isfinite(s.mu) && s.mu >= 0.0, "mu", ">= 0", s.mu);
  require(std::isfinite(s.gamma_dot) && s.gamma_dot >= 0.0, "gamma_dot", ">= 0 [1/t_col]",
          s.gamma_dot);
  require(std::isfinite(s.tau), "tau", "a finite number [1/t_col^2]", s.tau);
  require(std::isfinite(s.box) && s.box >= 8.0 * kRadius, "box", ">= 8 [a]", s.box);
  require(std::isfinite(s.dt) && s.dt > 0.0 && s.dt < 0.2, "dt", "in (0, 0.2) [t_col]", s.dt);
  require(std::isfinite(s.velocity_noise), "velocity_noise", "finite", s.velocity_noise);
  require(std::isfinite(s.restitution) && s.restitution > 0.0 && s.restitution <= 1.0,
          "restitution", "in (0, 1] (1: no normal damping)", s.restitution);
  if (s.particle_count() < 2)
    throw SceneError("nu", "nu * box^2 / pi must give at least 2 disks, got N = " +
                               std::to_string(s.particle_count()));
  const double realised = s.realised_nu();
  require(realised < kClosePacking, "nu", "such that N pi / box^2 < 0.9069 after rounding N",
          realised);
}

bool is_dense(const Scene& scene) {
  return scene.nu > kDenseWarning;
}

EffectSet effects_of(const Scene& scene) {
  EffectSet e;
  e.friction = scene.mu > 0.0;
  e.normal_damping = scene.restitution < 1.0;
  e.torque = scene.tau != 0.0;
  e.shear = scene.gamma_dot > 0.0;
  return e;
}

}  // namespace spinshear::engine
