#pragma once
// The contact value g0 = lim g(r), r → 2a⁺, by a fit whose window follows the width of the
// contact peak (physics.md §6 and §13). Soft disks have a peak at contact that narrows as ν
// grows (about 0.01a at ν = 0.8, γ̇ t_col = 1e-3), so a window of fixed width reads too low in
// dense states; this one is chosen from the measured peak and is stable when halved or doubled.
//
// Pairs within kWidestWindow of contact are counted on a ladder of windows ("rungs")
// w_k = kWidestWindow / 2^k, each with kRungBins bins of width w_k / kRungBins: a pair at
// distance x from contact costs one increment per rung with w_k > x (seven at x = 0.005a). Per
// g(r) evaluation each window's contact value is a straight-line fit over its bins (linear in
// the counts, so the mean of the per-evaluation values is the fit of the mean g(r)), block
// averaged; at the end the window is picked from the time-averaged counts.
#include <array>
#include <cstdint>
#include <vector>

#include "spinshear/engine/scene.hpp"
#include "spinshear/engine/statistics.hpp"

namespace spinshear::engine {

/// The ladder's geometry; every number in units of a.
struct ContactLadder {
  static constexpr std::size_t kRungs = 12;
  static constexpr std::size_t kRungBins = 16;
  /// The fit uses kFitBins bins of width w/kFitBins (pairs of the rung's bins).
  static constexpr std::size_t kFitBins = 8;
  static constexpr double kWidestWindow = 0.4;
  /// Fit windows are rungs from this one on (w <= 0.1a, the fixed window of the old estimator);
  /// the wider ones serve to measure the width of the peak.
  static constexpr std::size_t kWidestFitRung = 2;
  /// The window is the rung nearest to the peak's half width / kWidthPerWindow (in log w): the
  /// linear fit's bias is then below 2 %, and below 4 % at twice the window.
  static constexpr double kWidthPerWindow = 8.0;

  static double window(std::size_t rung);
};

/// Which window was chosen and why, with the estimate at its neighbours (the stability check:
/// window and bin width halved and doubled around the choice).
struct ContactWindowChoice {
  std::size_t rung = 0;
  double window = 0;  ///< w [a]
  /// Half width of the contact peak [a]: where g − 1 first falls clearly below half its
  /// contact value; +inf when it does not within the widest rung (a dilute gas: no peak).
  double peak_width = 0;
  /// g0 from the time-averaged counts: at the choice, with the window halved and doubled (bins
  /// of w/8 kept), and with the bins halved and doubled (window kept); NaN where the ladder has
  /// no such window.
  double g0 = 0, half_window = 0, double_window = 0, half_bins = 0, double_bins = 0;
  /// The block standard errors of the neighbouring rungs (window and bins halved: rung + 1;
  /// doubled: rung − 1): how the error moves with the window; NaN where there is none.
  double half_window_error = 0, double_window_error = 0;
};

/// What the estimator has gathered over a window: its exact state (checkpoints copy it).
struct ContactValueState {
  /// Pairs per rung and bin over all evaluations (kRungs × kRungBins, rung-major).
  std::vector<std::uint64_t> counts;
  /// Per fit rung (kWidestFitRung .. kRungs − 1): the block series of the contact value.
  std::array<OnlineBlocking, ContactLadder::kRungs> blocking;
  std::array<DriftSeries, ContactLadder::kRungs> drift;
  std::uint64_t evaluations = 0;
};

class ContactValueEstimator {
 public:
  /// `search_range`: the pairs counted reach r < search_range (rungs beyond it are not used);
  /// `pairs`: N(N − 1)/2, or with sizes the pair weight Σ_{i<j} ((r_i + r_j)/2a)² (the scaled
  /// shells' area, physics.md §12); `area`: L².
  ContactValueEstimator(double search_range, double pairs, double area);

  /// One evaluation's counts, kRungs × kRungBins (rung-major), all zero: count_pair fills them,
  /// on any thread (a sample's pair search may run beside the steps, protocol.cpp), and
  /// add_evaluation hands them over.
  static std::vector<std::uint64_t> empty_evaluation() {
    return std::vector<std::uint64_t>(ContactLadder::kRungs * ContactLadder::kRungBins, 0);
  }
  /// One pair of an evaluation at centre distance r; with disks of several sizes r is the
  /// distance scaled to the pair's size, 2a r / (r_i + r_j).
  static void count_pair(std::vector<std::uint64_t>& evaluation, double r) {
    const double x = r - 2.0 * kRadius;
    if (!(x >= 0.0 && x < ContactLadder::kWidestWindow)) return;
    // rung k's bin is floor(x / (w_k / 16)) = floor(u 2^k), u = 16 x / w_0
    double u = x * (static_cast<double>(ContactLadder::kRungBins) / ContactLadder::kWidestWindow);
    for (std::size_t k = 0; k < ContactLadder::kRungs; ++k, u *= 2.0) {
      const auto bin = static_cast<std::size_t>(u);
      if (bin >= ContactLadder::kRungBins) break;
      ++evaluation[k * ContactLadder::kRungBins + bin];
    }
  }
  /// Adds an evaluation's counts, and its per-window contact values to their block series.
  void add_evaluation(const std::vector<std::uint64_t>& evaluation);

  /// The window picked from the counts so far (physics.md §13); rung 0 when nothing was counted.
  ContactWindowChoice choose() const;
  /// The block estimate of the contact value at a fit rung, with its drift test.
  BlockEstimate estimate(std::size_t rung) const;
  std::uint64_t evaluations() const { return state_.evaluations; }
  /// The rungs inside the pair search.
  std::size_t first_usable_rung() const { return first_usable_; }
  /// Pairs per rung and bin over all evaluations (kRungs × kRungBins, rung-major).
  const std::vector<std::uint64_t>& counts() const { return state_.counts; }

  /// The exact state (checkpoints).
  const ContactValueState& state() const { return state_; }
  /// Restores a state of an estimator with the same ladder; throws std::invalid_argument when
  /// its counts do not fit.
  void restore(ContactValueState state);

 private:
  /// Ideal-gas pairs per evaluation in bin b (of width w_k / bins_per_window) of rung k.
  double ideal(std::size_t rung, std::size_t bin, std::size_t bins_per_window) const;
  /// Unweighted straight-line fit, evaluated at r = 2a, of g over the first `bins` bins of rung
  /// `rung` merged `merge` at a time (bins of width merge w_k / kRungBins from 2a on), from the
  /// counts `rung_counts` of that rung gathered over `evaluations` evaluations.
  double fit(const std::uint64_t* rung_counts, std::size_t rung, std::size_t merge,
             std::size_t bins, double evaluations) const;
  /// The same from the counts of all evaluations; NaN for a rung outside the pair search.
  double total_fit(std::size_t rung, std::size_t merge, std::size_t bins) const;
  /// Half width of the peak for a contact value g_contact (ContactWindowChoice::peak_width).
  double peak_width(double g_contact) const;

  ContactValueState state_;
  double pairs_, area_;
  std::size_t first_usable_ = 0;
};

}  // namespace spinshear::engine
