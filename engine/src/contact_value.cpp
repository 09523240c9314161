#include "spinshear/engine/contact_value.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "spinshear/engine/particles.hpp"

namespace spinshear::engine {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kBins = ContactLadder::kRungBins;
}  // namespace

double ContactLadder::window(std::size_t rung) {
  return std::ldexp(kWidestWindow, -static_cast<int>(rung));
}

ContactValueEstimator::ContactValueEstimator(double search_range, double pairs, double area)
    : pairs_(pairs), area_(area) {
  state_.counts.assign(ContactLadder::kRungs * kBins, 0);
  // A rung is usable when every pair inside its window is in the pair search.
  while (first_usable_ + 1 < ContactLadder::kRungs &&
         2.0 * kRadius + ContactLadder::window(first_usable_) > search_range)
    ++first_usable_;
}

void ContactValueEstimator::restore(ContactValueState state) {
  if (state.counts.size() != state_.counts.size())
    throw std::invalid_argument("the contact ladder's counts have another size");
  state_ = std::move(state);
}

double ContactValueEstimator::ideal(std::size_t rung, std::size_t bin,
                                    std::size_t bins_per_window) const {
  const double width = ContactLadder::window(rung) / static_cast<double>(bins_per_window);
  const double r0 = 2.0 * kRadius + static_cast<double>(bin) * width, r1 = r0 + width;
  return pairs_ * M_PI * (r1 * r1 - r0 * r0) / area_;
}

double ContactValueEstimator::fit(const std::uint64_t* rung_counts, std::size_t rung,
                                  std::size_t merge, std::size_t bins, double evaluations) const {
  // Intercept of the least-squares line through equally spaced bin centres x_j = (j + ½) δ:
  // Σ_j c_j g_j with c_j = 1/B − 6 (j + ½ − B/2) / (B² − 1).
  const double b = static_cast<double>(bins);
  const std::size_t bins_per_window = kBins / merge;
  double value = 0.0;
  for (std::size_t j = 0; j < bins; ++j) {
    std::uint64_t count = 0;
    for (std::size_t m = 0; m < merge; ++m) count += rung_counts[j * merge + m];
    const double g = static_cast<double>(count) / (evaluations * ideal(rung, j, bins_per_window));
    const double c = 1.0 / b - 6.0 * (static_cast<double>(j) + 0.5 - 0.5 * b) / (b * b - 1.0);
    value += c * g;
  }
  return value;
}

double ContactValueEstimator::total_fit(std::size_t rung, std::size_t merge,
                                        std::size_t bins) const {
  if (rung < first_usable_ || rung >= ContactLadder::kRungs || state_.evaluations == 0) return kNaN;
  return fit(state_.counts.data() + rung * kBins, rung, merge, bins,
             static_cast<double>(state_.evaluations));
}

void ContactValueEstimator::add_evaluation(const std::vector<std::uint64_t>& evaluation) {
  if (evaluation.size() != state_.counts.size())
    throw std::invalid_argument("a contact-ladder evaluation needs kRungs x kRungBins counts");
  for (std::size_t k = 0; k < state_.counts.size(); ++k) state_.counts[k] += evaluation[k];
  ++state_.evaluations;
  for (std::size_t k = ContactLadder::kWidestFitRung; k < ContactLadder::kRungs; ++k) {
    const double value = fit(evaluation.data() + k * kBins, k, 2, ContactLadder::kFitBins, 1.0);
    state_.blocking[k].add(value);
    state_.drift[k].add(value);
  }
}

double ContactValueEstimator::peak_width(double g_contact) const {
  if (!(g_contact > 1.0)) return std::numeric_limits<double>::infinity();
  const double target = 1.0 + 0.5 * (g_contact - 1.0);
  const double evaluations = static_cast<double>(state_.evaluations);
  // The annuli [w_k/2, w_k) tile the ladder outward from contact. The first one whose mean g
  // lies below the target by more than three Poisson errors is past the half width; it is
  // placed between that annulus's centre and the previous one's by interpolating log g.
  double inner_centre = 0.0, inner_mean = 0.0;
  for (std::size_t k = ContactLadder::kRungs; k-- > first_usable_;) {
    std::uint64_t count = 0;
    for (std::size_t b = kBins / 2; b < kBins; ++b) count += state_.counts[k * kBins + b];
    const double n = static_cast<double>(count);
    const double ideal_pairs = evaluations * ideal(k, 1, 2);  // the outer half of rung k
    const double centre = 0.75 * ContactLadder::window(k), mean = n / ideal_pairs;
    if (n + 3.0 * std::sqrt(n) < target * ideal_pairs) {
      if (!(inner_mean > target) || !(mean > 0.0)) return centre;
      const double t = std::log(inner_mean / target) / std::log(inner_mean / mean);
      return inner_centre * std::pow(centre / inner_centre, std::clamp(t, 0.0, 1.0));
    }
    inner_centre = centre;
    inner_mean = mean;
  }
  return std::numeric_limits<double>::infinity();
}

ContactWindowChoice ContactValueEstimator::choose() const {
  ContactWindowChoice choice;
  const std::size_t widest = std::max(ContactLadder::kWidestFitRung, first_usable_);
  choice.rung = widest;
  choice.window = ContactLadder::window(widest);
  choice.peak_width = kNaN;
  choice.g0 = choice.half_window = choice.double_window = choice.half_bins = choice.double_bins =
      choice.half_window_error = choice.double_window_error = kNaN;
  if (state_.evaluations == 0) return choice;
  std::size_t rung = widest;
  double g_contact = total_fit(rung, 2, ContactLadder::kFitBins);
  double width = peak_width(g_contact);
  // A fixed point: the window follows the peak's width, which follows the contact value.
  for (std::size_t iteration = 0; iteration < ContactLadder::kRungs; ++iteration) {
    // The rung nearest to width / kWidthPerWindow on the ladder's logarithmic scale.
    std::size_t next = ContactLadder::kRungs - 1;
    for (std::size_t k = widest; k < ContactLadder::kRungs; ++k)
      if (ContactLadder::window(k) <= std::sqrt(2.0) * width / ContactLadder::kWidthPerWindow) {
        next = k;
        break;
      }
    if (next == rung && iteration > 0) break;
    rung = next;
    g_contact = total_fit(rung, 2, ContactLadder::kFitBins);
    width = peak_width(g_contact);
  }
  choice.rung = rung;
  choice.window = ContactLadder::window(rung);
  choice.peak_width = width;
  choice.g0 = total_fit(rung, 2, ContactLadder::kFitBins);
  choice.half_window = total_fit(rung, 2, ContactLadder::kFitBins / 2);
  choice.double_window = rung > 0 ? total_fit(rung - 1, 1, kBins) : kNaN;
  choice.half_bins = total_fit(rung, 1, kBins);
  choice.double_bins = total_fit(rung, 4, ContactLadder::kFitBins / 2);
  if (rung + 1 < ContactLadder::kRungs)
    choice.half_window_error = state_.blocking[rung + 1].estimate().standard_error;
  if (rung > widest)
    choice.double_window_error = state_.blocking[rung - 1].estimate().standard_error;
  return choice;
}

BlockEstimate ContactValueEstimator::estimate(std::size_t rung) const {
  BlockEstimate e = state_.blocking[rung].estimate();
  if (state_.drift[rung].count() == e.samples) e.drift = state_.drift[rung].test();
  return e;
}

}  // namespace spinshear::engine
