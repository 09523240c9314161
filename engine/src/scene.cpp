#include "spinshear/engine/scene.hpp"

#include <cmath>

#include "sized_placement.hpp"
#include "spinshear/engine/contact_laws.hpp"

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
  if (sizes.kind == SizeKind::given) return sizes.radii.size();
  if (sizes.monodisperse())
    return static_cast<std::uint64_t>(std::llround(nu * box * box / (M_PI * kRadius * kRadius)));
  return static_cast<std::uint64_t>(
      std::llround(nu * box * box / (M_PI * sizes.mean_square_radius())));
}

double Scene::realised_nu() const {
  if (sizes.monodisperse())
    return static_cast<double>(particle_count()) * M_PI * kRadius * kRadius / (box * box);
  return M_PI * sum_square_radii(sizes, particle_count()) / (box * box);
}

double Scene::effective_velocity_noise() const {
  if (velocity_noise >= 0.0) return velocity_noise;
  return gamma_dot > 0.0 ? kRadius * gamma_dot : 0.01;
}

namespace {
void require(const ParameterSpec& spec, double value) {
  if (!spec.allows(value)) throw SceneError(std::string(spec.name), spec.refusal(value));
}

std::string names(std::span<const LawDescription> laws) {
  std::string text;
  for (std::size_t i = 0; i < laws.size(); ++i)
    text += (i == 0                 ? "'"
             : i + 1 == laws.size() ? " or '"
                                    : ", '") +
            std::string(laws[i].name) + "'";
  return text;
}

void require_law(std::span<const LawDescription> laws, const char* key, const std::string& name) {
  if (find_law(laws, name) == nullptr)
    throw SceneError(key, std::string(key) + " must be " + names(laws) + ", got '" + name + "'");
}
}  // namespace

void validate(const Scene& s) {
  namespace sp = scene_parameters;
  require(sp::nu, s.nu);
  require(law_parameters::mu, s.mu);
  require(sp::gamma_dot, s.gamma_dot);
  require(sp::tau, s.tau);
  require(sp::box, s.box);
  require(sp::dt, s.dt);
  if (!(s.velocity_noise < 0.0)) require(sp::velocity_noise, s.velocity_noise);
  require(law_parameters::restitution, s.restitution);
  require_law(normal_laws(), "normal", s.normal);
  require_law(tangential_laws(), "tangential", s.tangential);
  require(law_parameters::tangential_stiffness, s.tangential_stiffness);
  // The friction rule is the Coulomb law's discretisation; the spring caps its own force, and a
  // rule it would ignore must not give a second run id for the same physics.
  if (s.friction == FrictionRule::sign && s.tangential != "coulomb")
    throw SceneError("friction",
                     "friction = 'sign' is a rule of tangential = 'coulomb'; "
                     "tangential = '" +
                         s.tangential +
                         "' caps its own force at mu F_n: leave friction at 'capped'");
  validate(s.sizes);
  if (s.particle_count() < 2)
    throw SceneError("nu", "nu * box^2 / (pi <r^2>) must give at least 2 disks, got N = " +
                               std::to_string(s.particle_count()));
  const double realised = s.realised_nu();
  if (!(realised < kClosePacking))
    throw SceneError("nu", "nu must be such that sum(pi r^2) / box^2 < " +
                               ParameterSpec::number(kClosePacking, 4) + " after rounding N, got " +
                               ParameterSpec::number(realised, 10));
  // Δt must resolve the smallest pair's contact: with m ∝ r² and one stiffness its time scales
  // with r (physics.md §12), so the bound Δt < 0.2 t_col of two disks of radius a shrinks by
  // r_min / a (for Hertz, whose contacts of small disks are also softer, this is the stricter
  // bound of the two).
  if (!s.sizes.monodisperse()) {
    const double smallest = s.sizes.min_radius(s.particle_count());
    const double largest_dt = scene_parameters::dt.upper->value * smallest / kRadius;
    if (!(s.dt < largest_dt))
      throw SceneError("dt",
                       "dt must be < " + ParameterSpec::number(largest_dt, 5) +
                           " [t_col] for disks down to r = " + ParameterSpec::number(smallest, 5) +
                           " a (the smallest pair's contact time scales with r), got " +
                           ParameterSpec::number(s.dt, 10));
  }
  // The neighbour lists need three cells of 2 r_max + skin across the box: the placement's (its
  // radii inflated by 0.3 %, its skin 0.5 a against a run's 0.3 a) is the one that binds.
  const double smallest_box = 3.0 * (2.0 * kInflation * s.max_radius() + kPlacementSkin);
  if (!s.sizes.monodisperse() && s.box < smallest_box)
    throw SceneError("box",
                     "box must be >= " + ParameterSpec::number(smallest_box, 5) +
                         " [a] for disks up to r = " + ParameterSpec::number(s.max_radius(), 5) +
                         " a, got " + ParameterSpec::number(s.box, 10));
}

bool is_dense(const Scene& scene) {
  return scene.nu > kDenseWarning;
}

// The one place where a scene's parameters decide its effects (engine/src/effects.hpp maps
// each flag to a kernel type).
EffectSet effects_of(const Scene& scene) {
  EffectSet e;
  const LawDescription* normal = find_law(normal_laws(), scene.normal);
  const LawDescription* tangential = find_law(tangential_laws(), scene.tangential);
  e.normal = normal != nullptr ? normal->name : normal_laws()[0].name;
  e.tangential = tangential != nullptr ? tangential->name : tangential_laws()[0].name;
  e.friction = scene.mu > 0.0;
  e.sign_rule = scene.friction == FrictionRule::sign;
  e.normal_damping = scene.restitution < 1.0;
  e.torque = scene.tau != 0.0;
  e.shear = scene.gamma_dot > 0.0;
  e.sizes = !scene.sizes.monodisperse();
  return e;
}

}  // namespace spinshear::engine
