#pragma once
// Collision statistics of physics.md §8 pooled over runs: β̄(ϑ) with Δβ(ϑ) and counts, the
// impact-angle density P(ϑ), β̄ = ∫ β̄(ϑ) P(ϑ) dϑ, and the interference distribution P(n_int).
// Inputs are the per-run SQL reductions of campaign.hpp; pooling is exact (every collision of
// every run counts once).
#include <cstdint>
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
  double roughness_mean_error = 0;  ///< Δβ(ϑ)/√n: the standard error of β̄(ϑ)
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
  /// Its statistical error, collisions taken as independent: sqrt(Σ_b (P_b w)² Δβ_b² / n_b).
  double mean_roughness_error = 0;
};

/// Pools the runs (each must have the same number of ϑ bins) into §8's statistics.
/// Throws std::invalid_argument when the runs have different binnings.
ImpactAngleStatistics impact_angle_statistics(const std::vector<const RunCollisions*>& runs);

struct InterferenceBin {
  std::int64_t interference = 0;  ///< n_int
  std::uint64_t collisions = 0;
  double probability = 0;        ///< P(n_int) = collisions / all
  double probability_error = 0;  ///< binomial: sqrt(P (1 − P) / all)
};

struct InterferenceDistribution {
  std::vector<InterferenceBin> bins;  ///< every n_int from 0 to the largest seen (zeros included)
  std::uint64_t collisions = 0;
  double mean = 0;  ///< ⟨n_int⟩
};

InterferenceDistribution interference_distribution(const std::vector<const RunCollisions*>& runs);

}  // namespace spinshear::analysis
