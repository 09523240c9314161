#pragma once
// Pair distribution g(r) from a histogram of pair distances and its contact value g0
// (physics.md §6), for the 2D square periodic box of §1.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "spinshear/analysis/fits.hpp"

namespace spinshear::analysis {

/// One bin [r_lower, r_upper) of g(r).
struct PairDistributionBin {
  double r_lower = 0.0;
  double r_upper = 0.0;
  double r_centre = 0.0;
  double g = 0.0;
  double g_error = 0.0;          ///< Poisson: sqrt(max(count, 1)) / ideal_gas_pairs
  double pair_count = 0.0;       ///< pairs counted over all samples
  double ideal_gas_pairs = 0.0;  ///< pairs an ideal gas puts in the shell over all samples
};

/// Normalises pair counts (each pair once, summed over `samples` configurations) in the
/// bins [r_min + k dr, r_min + (k + 1) dr) by the ideal gas: per sample a shell expects
/// N(N − 1)/2 · π((r + dr)² − r²)/A pairs, so g = count / (samples · that). Poisson error
/// bars sqrt(count)/(samples · expected); an empty bin gets the error of one count, so
/// that every error bar is positive. Valid for r + dr ≤ L/2 = √A/2 (minimum image in the
/// square box of §1); beyond that, or for inconsistent inputs, std::invalid_argument.
std::vector<PairDistributionBin> normalise_pair_distribution(const std::vector<double>& pair_counts,
                                                             double r_min, double bin_width,
                                                             std::uint64_t samples,
                                                             std::uint64_t particle_count,
                                                             double box_area);

/// Contact value g0 = lim g(r), r → 2a⁺ (§6).
struct ContactValue {
  double g0 = 0.0;
  double g0_error = 0.0;
  double fit_window = 0.0;  ///< w: the fit used the bins inside [2a, 2a + w]
  std::size_t bins_used = 0;
  StraightLineFit fit;  ///< g ≈ intercept + slope (r − 2a); intercept = g0
};

/// Weighted straight-line fit of g(r) over the bins lying inside [2a, 2a + w] (bin centres
/// as abscissae), extrapolated to r = 2a. w defaults to 0.1 a. Needs at least 2 bins in
/// the window (std::invalid_argument otherwise: use finer bins or a wider window).
ContactValue contact_value(const std::vector<PairDistributionBin>& bins, double radius = 1.0,
                           std::optional<double> fit_window = std::nullopt);

}  // namespace spinshear::analysis
