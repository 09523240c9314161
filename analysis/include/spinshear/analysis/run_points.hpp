#pragma once
// Parameter points and series: how runs are matched to the study's figures. Replicas of one
// parameter point (the same state: every parameter of schema::state_parameters(), ν, μ, γ̇, τ̃,
// e, L, Δt, the friction rule and whatever else the registry holds; they differ only in seed,
// replica number and what they measured) are averaged; a series is every point of one state but
// for γ̇ and τ̃, its abscissae.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/theory.hpp"

namespace spinshear::analysis {

/// The state of a run, a point or a series: the values of the state parameters by runs column.
using State = std::map<std::string, schema::ParameterValue, std::less<>>;
/// γ̇ and τ̃: the runs columns in which the points of one series differ.
bool is_abscissa(std::string_view column);
/// a before b: by the state parameters in the registry's order, γ̇ and τ̃ last; values within
/// 1e-9 relative are equal.
bool state_before(const State& a, const State& b);

struct RunPoint {
  double nu_requested = 0, nu = 0, mu = 0, gamma_dot = 0, tau = 0, box = 0, dt = 0;
  double tau_scaled = std::numeric_limits<double>::quiet_NaN();
  double restitution = 1.0;  ///< normal restitution e (physics.md §2)
  std::string friction_rule;
  State state;                         ///< every state parameter, γ̇ and τ̃ too
  bool monodisperse = true;            ///< disks of one size: the theories of §8–§10 apply
  std::vector<const RunRecord*> runs;  ///< the replicas

  /// Replica average of a summary: mean of the replicas' means, error sqrt(Σ σ_i²)/n, over the
  /// replicas that have it (unavailable when none has; error NaN when one lacks its error).
  Estimate raw(std::string_view observable) const;
  Estimate bagnold(std::string_view observable) const;
  /// g0 refitted from the pair_distribution rows (replica average as above).
  Estimate g0_pair_distribution() const;
  /// The collision statistics of the replicas that recorded collisions.
  std::vector<const RunCollisions*> collisions() const;
  std::vector<std::string> run_ids() const;
  bool sheared() const { return gamma_dot > 0.0; }
  bool torqued() const { return tau != 0.0; }
};

struct MatchOptions {
  /// |ν_requested − ν_figure| ≤ this matches (requested ν is exact; realised ν differs by
  /// rounding N, so figures select on runs.nu_requested).
  double nu_tolerance = 0.005;
  double mu_tolerance = 1e-6;
};

/// |value − wanted| ≤ tolerance.
bool matches(double value, double wanted, double tolerance);

/// Groups replicas into parameter points, sorted by (ν_requested, μ, the other state parameters
/// in the registry's order, γ̇, τ̃).
std::vector<RunPoint> group_replicas(const std::vector<RunRecord>& runs);

/// All points of one physical state but for γ̇ and τ̃, in the order of group_replicas. The
/// resolutions Δt and L (schema::Parameter::resolution) split series only where the study
/// measures one physical point at several values of them; a planned study's per-point choice
/// does not.
struct Series {
  double nu_requested = 0, mu = 0;
  double restitution = 1.0;  ///< e of every point (runs of different e never share a series)
  State state;               ///< every state parameter but γ̇, τ̃ and the resolutions not swept
                             ///< (runs that differ in one of these never share a series)
  bool monodisperse = true;  ///< disks of one size (RunPoint::monodisperse)
  std::vector<const RunPoint*> points;
  std::vector<std::string> run_ids() const;
};
/// Series by (ν_requested, μ) within the tolerances and every other physical state parameter
/// equal, sorted by (ν, μ, the others in the registry's order).
std::vector<Series> group_series(const std::vector<RunPoint>& points,
                                 const MatchOptions& options = {});

/// The inputs of Lun's theory (§9) measured in one point: T_t, T_r, g0 (summaries), the realised
/// ν and ρ = m n = ν/π (a = m = 1), with roughness `beta`, the point's restitution e, K = 1/2,
/// d = 2. nullopt, with the reason in `why`, when the point lacks one of them (g0 needs g(r) to
/// be recorded), and for disks of several sizes: the theory is for one size (physics.md §12).
std::optional<LunInputs> lun_inputs(const RunPoint& point, double beta, std::string* why = nullptr);

/// Lun's simple-shear stresses of a sheared point in Bagnold units (divided by m γ̇²): σ̃_+^(k),
/// σ̃_+^(c), σ̃_+ at the point's γ̇ and σ̃_− at its measured mismatch R (§9, docs/engine.md:
/// σ_+^(c) = X_c γ̇/2). nullopt when lun_inputs is, or γ̇ = 0.
std::optional<LunStresses> lun_bagnold_stresses(const RunPoint& point, double beta,
                                                std::string* why = nullptr);

}  // namespace spinshear::analysis
