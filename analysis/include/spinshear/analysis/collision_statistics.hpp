#pragma once
// Collision statistics of physics.md §8 pooled over runs: β̄(ϑ) with Δβ(ϑ) and counts, the
// impact-angle density P(ϑ), β̄ = ∫ β̄(ϑ) P(ϑ) dϑ, the robust estimators (per bin the regression
// −Σ ξ̌_t ξ_t / Σ ξ_t² and the median; overall the ξ_t²-weighted β̄_w), and the interference
// distribution P(n_int). Inputs are the per-run SQL reductions of campaign.hpp; pooling is exact
// (every collision of every run counts once).
//
// Errors. Collisions are not independent in dense flows (the same pairs collide again,
// interfering collisions cluster), so the `*_error` fields are jackknife errors over blocks in
// time: each run's window is cut into equal spans of first_step, and every (run, block) is one
// unit; `error_method` says so. The errors that treat collisions as independent are kept beside
// them (`*_error_independent`); β̄'s includes the spread of β̄(ϑ) between bins.
#include <cstdint>
#include <string>
#include <vector>

#include "spinshear/analysis/campaign.hpp"

namespace spinshear::analysis {

struct ImpactAngleBin {
  double theta_lower = 0, theta_upper = 0, theta = 0;  ///< edges and centre [rad]
  std::uint64_t collisions = 0;                        ///< collisions with ϑ in the bin
  double density = 0, density_error = 0;  ///< P(ϑ) = collisions / (all with ϑ · width), Poisson
  std::uint64_t roughness_samples = 0;    ///< collisions with β defined (complete, ξ_t ≠ 0)
  double roughness_mean = 0;              ///< β̄(ϑ); NaN without samples
  double roughness_std = 0;  ///< Δβ(ϑ): the standard deviation of β in the bin; NaN below 2 samples
  double roughness_mean_error = 0;              ///< standard error of β̄(ϑ) (see error_method)
  double roughness_mean_error_independent = 0;  ///< Δβ(ϑ)/√n
  double density_error_independent = 0;         ///< Poisson √n_b / (N w)
  /// Regression estimate −Σ ξ̌_t ξ_t / Σ ξ_t² of the bin: robust to ξ_t → 0 (NaN without samples).
  double roughness_regression = 0;
  double roughness_regression_error = 0;
  /// Median of β in the bin (from a histogram of width 0.005 over [−2, 2]; NaN when the median
  /// lies outside it or without samples).
  double roughness_median = 0;
};

struct ImpactAngleStatistics {
  std::vector<ImpactAngleBin> bins;
  std::uint64_t collisions = 0;         ///< all rows of the runs
  std::uint64_t with_angle = 0;         ///< ϑ defined (ξ_n > 0)
  std::uint64_t undefined_angle = 0;    ///< ξ_n ≤ 0 at the first overlapping step
  std::uint64_t incomplete = 0;         ///< no post state (window ended)
  std::uint64_t roughness_samples = 0;  ///< β defined
  /// β̄ = ∫ β̄(ϑ) P(ϑ) dϑ = Σ_b β̄_b P_b w over the bins with β samples, P renormalised over those
  /// bins (so β̄ is a weighted mean of β̄(ϑ)); NaN without any β.
  double mean_roughness = 0;
  double mean_roughness_error = 0;  ///< standard error of β̄ (see error_method)
  /// β̄'s error with collisions taken as independent: the within-bin part Σ_b (P_b w)² Δβ_b²/m_b
  /// plus the between-bin part Σ_b (P_b w)(β̄_b − β̄)²/N of the multinomial weights P_b w.
  double mean_roughness_error_independent = 0;
  /// β̄_w = −Σ ξ̌_t ξ_t / Σ ξ_t² over all collisions: the ξ_t²-weighted mean of β that enters
  /// the tangential energy balance of Lun's η2 (§8), robust to ξ_t → 0.
  double weighted_roughness = 0;
  double weighted_roughness_error = 0;
  std::size_t error_units = 0;  ///< jackknife units (run, time block) with collisions
  std::string error_method;     ///< how the `*_error` fields were obtained
};

/// Pools the runs (each must have the same number of ϑ bins) into §8's statistics.
/// Throws std::invalid_argument when the runs have different binnings.
ImpactAngleStatistics impact_angle_statistics(const std::vector<const RunCollisions*>& runs);

struct InterferenceBin {
  std::int64_t interference = 0;  ///< n_int
  std::uint64_t collisions = 0;
  double probability = 0;        ///< P(n_int) = collisions / all
  double probability_error = 0;  ///< jackknife over time blocks (binomial without blocks)
  double probability_error_independent = 0;  ///< binomial: sqrt(P (1 − P) / all)
};

struct InterferenceDistribution {
  std::vector<InterferenceBin> bins;  ///< every n_int from 0 to the largest seen (zeros included)
  std::uint64_t collisions = 0;
  double mean = 0;  ///< ⟨n_int⟩
  std::size_t error_units = 0;
  std::string error_method;
};

InterferenceDistribution interference_distribution(const std::vector<const RunCollisions*>& runs);

}  // namespace spinshear::analysis
