#pragma once
// Observers of physics.md §6 over the measurement window: per-sample observables, their
// block averages, g(r) with its contact value g0, and profiles across y.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "spinshear/engine/bond_order.hpp"
#include "spinshear/engine/contact_value.hpp"
#include "spinshear/engine/simulation.hpp"
#include "spinshear/engine/statistics.hpp"

namespace spinshear::engine {

/// Every sampled observable, in the order of `Sample::values`.
enum class Observable : std::size_t {
  sigma_xx_kinetic,
  sigma_xy_kinetic,
  sigma_yx_kinetic,
  sigma_yy_kinetic,
  sigma_xx_contact,
  sigma_xy_contact,
  sigma_yx_contact,
  sigma_yy_contact,
  sigma_plus,
  sigma_minus,
  sigma_plus_kinetic,
  sigma_plus_contact,
  sigma_minus_kinetic,
  sigma_minus_contact,
  pressure,
  pressure_kinetic,
  pressure_contact,
  T_t,
  T_r,
  omega_mean,
  R,
  Phi,
  dissipation,
  Z,
  energy_balance_residual,  ///< Φ − D − D_n: zero in a steady state
  spin_balance_residual,    ///< σ_− + n I τ̃ / 2: zero in a steady state
  psi6_local,               ///< mean |ψ6| of the disks (bond_order.hpp)
  psi6_global,              ///< |mean ψ6|: one orientation over the box
  crystalline_fraction,     ///< fraction of disks with |ψ6| > 0.7
  dissipation_normal,       ///< D_n: power of the normal dashpot per area (0 at e = 1)
  dissipation_halfstep,     ///< (1/A) Σ |f| |ξ_t(n+½)|: the half-step estimate of D
  count
};
inline constexpr std::size_t kObservableCount = static_cast<std::size_t>(Observable::count);
std::string_view name(Observable o);
/// The unit in reduced units (a = m = t_col = 1), e.g. "m/t^2" for a 2D stress.
std::string_view unit(Observable o);

struct Sample {
  std::uint64_t step = 0;
  double time = 0, strain = 0;
  std::array<double, kObservableCount> values{};
  double max_overlap = 0;
  double operator[](Observable o) const { return values[static_cast<std::size_t>(o)]; }
};

/// What a sample computes: everything, or what the warm-up's stability check reads (the
/// structure, the one pass over pairs beyond contact, is then left at 0).
enum class SampleParts { all, without_structure };

/// One sample from the state after a measured step and that step's contact sums.
Sample take_sample(const Simulation& simulation, const ContactSums& sums,
                   SampleParts parts = SampleParts::all);
/// Sets the structure observables of a sample (ψ6 and the crystalline fraction, physics.md §6)
/// from the bond order of its state.
void set_structure(Sample& sample, const BondOrder& order);

/// g(r) and its bins are in the pair distance scaled to the pair's size, 2a r / (r_i + r_j)
/// (physics.md §12), which is r itself for the seed's disks: contact is at 2a for every pair.
struct MeasurementOptions {
  double gr_range = 4.0;       ///< g(r) up to this (scaled) distance [a]
  double gr_bin_width = 0.01;  ///< [a]
  /// w of the fixed-window estimator g0_fit, a linear fit over [2a, 2a + w] (g0 itself
  /// chooses its window from the contact peak: contact_value.hpp)
  double g0_fit_width = 0.1;
  double profile_bin_width = 5.0;  ///< [a], bins across y
};

/// The accumulators of a measurement window: its exact state (checkpoints copy it).
struct MeasurementState {
  std::array<OnlineBlocking, kObservableCount> blocking;
  /// The same series in time order, for the drift test of the window (physics.md §13).
  std::array<DriftSeries, kObservableCount> drift;
  OnlineBlocking g0_blocking;  ///< of g0_fit
  DriftSeries g0_drift;
  std::vector<std::uint64_t> gr_counts;
  std::uint64_t gr_samples = 0, samples = 0;
  double max_overlap = 0;
  std::vector<double> profile_vx, profile_omega, profile_count;
  /// Σ π r² of the disks in each bin (disks of several sizes; empty for the seed's).
  std::vector<double> profile_area;
};

struct ProfileBin {
  double y_centre = 0, velocity_x = 0, omega = 0, nu = 0;
  double affine_velocity_x = 0;  ///< γ̇ (y − L/2)
};

struct Summary {
  std::array<BlockEstimate, kObservableCount> observables{};
  /// The contact value with its window tied to the contact peak (physics.md §6, §13); its mean
  /// is NaN when the window's g(r) evaluations are not all in the ladder's counts (a run grown
  /// from a checkpoint of a spinshear before it).
  BlockEstimate g0;
  ContactWindowChoice g0_window;
  /// The fixed-window estimator of earlier versions: a linear fit over [2a, 2a + g0_fit_width].
  BlockEstimate g0_fit;
  double g0_fit_width = 0;
  std::uint64_t samples = 0, gr_samples = 0;
  double max_overlap = 0;  ///< largest overlap seen at any sample [a]
  std::vector<ProfileBin> profile;
  /// rms over bins of (v_x(y) − γ̇ (y − L/2)) / (γ̇ L / 2): deviation from uniform shear; NaN
  /// when undefined (γ̇ = 0, or no bin holds a disk).
  double profile_deviation = 0;
  std::vector<double> gr_r, gr_g;  ///< bin centres and g(r)
  const BlockEstimate& operator[](Observable o) const {
    return observables[static_cast<std::size_t>(o)];
  }
};

/// The observables whose drift tests decide whether a window is a steady state (physics.md
/// §13): the stress, the pressure and the temperature. The others' tests are information: with
/// some 35 observables at about 2 % false alarms each, "any drifts" would flag half of the
/// steady windows.
inline constexpr std::array<Observable, 3> kSteadyStateObservables = {
    Observable::sigma_plus, Observable::pressure, Observable::T_t};

/// Whether `summary`'s window is a steady state: every observable of kSteadyStateObservables
/// passes its drift test; nullopt when one was not tested (too few blocks).
inline std::optional<bool> steady_state(const Summary& summary) {
  bool all = true;
  for (const Observable o : kSteadyStateObservables) {
    const std::optional<bool>& passes = summary[o].drift.stationary;
    if (!passes) return std::nullopt;
    all = all && *passes;
  }
  return all;
}

class Measurement {
 public:
  Measurement(const Simulation& simulation, const MeasurementOptions& options = {});

  /// add_values and add_profile of the simulation's state.
  void add(const Sample& sample, const Simulation& simulation);
  /// A sample's values into the block and drift series (and the sample count).
  void add_values(const Sample& sample);
  /// The profiles across y of a state, its disks by id.
  void add_profile(const Particles& by_id);
  /// Accumulates g(r) and the per-sample contact values g0 and g0_fit (costs one pair search).
  void add_pair_distribution(const Simulation& simulation);

  /// The pairs of one g(r) evaluation: its bins and the contact ladder's counts
  /// (ContactValueEstimator::count_pair).
  struct PairCounts {
    std::vector<std::uint64_t> bins, ladder;
  };
  /// The pairs of a state (its disks by id, the box at `offset`, after `step` steps) for one
  /// g(r) evaluation. It reads nothing but the options, so another thread may count while the
  /// measurement takes samples (protocol.cpp).
  PairCounts count_pairs(const Particles& by_id, const LeesEdwardsBox& box, double offset,
                         std::uint64_t step, VectorPath path) const;
  /// What add_pair_distribution adds, from counted pairs.
  void add_pair_counts(const PairCounts& counts);
  Summary summary() const;

  const std::vector<std::uint64_t>& gr_counts() const { return state_.gr_counts; }
  const MeasurementOptions& options() const { return options_; }
  std::uint64_t samples() const { return state_.samples; }
  const OnlineBlocking& blocking(Observable o) const {
    return state_.blocking[static_cast<std::size_t>(o)];
  }
  const OnlineBlocking& g0_blocking() const { return state_.g0_blocking; }
  /// Contact value of one g(r) histogram by an unweighted linear fit over [2a, 2a + w];
  /// linear in the counts, so the mean of per-sample values is the value of the mean g(r).
  static double contact_value(const std::vector<double>& g, double bin_width, double fit_width);

  /// The contact value's ladder (g0; its counts and block series are its exact state).
  const ContactValueEstimator& contact() const { return contact_; }

  /// The exact state (checkpoints), with contact().state().
  const MeasurementState& state() const { return state_; }
  /// Restores a state of a measurement with the same options; throws std::invalid_argument
  /// when its bins do not fit.
  void restore(MeasurementState state, ContactValueState contact);

 private:
  MeasurementOptions options_;
  // The pairs of one g(r) sample into `counts` and the contact value's ladder: one cell pass
  // for disks of one size, a neighbour list at the scaled reach for several (physics.md §12).
  void pair_counts(const Particles& p, const LeesEdwardsBox& box, double delta, VectorPath path,
                   PairCounts& counts) const;
  void sized_pair_counts(const Particles& p, const LeesEdwardsBox& box, double delta,
                         std::uint64_t step, PairCounts& counts) const;

  MeasurementState state_;
  ContactValueEstimator contact_;
  double length_, gamma_dot_;
  std::size_t particle_count_;
  bool sized_;
  double pair_weight_;  ///< Σ_{i<j} ((r_i + r_j)/2a)²: N(N−1)/2 for the seed's disks
  std::vector<double> normalise(const std::vector<std::uint64_t>& counts,
                                std::uint64_t samples) const;
};

}  // namespace spinshear::engine
