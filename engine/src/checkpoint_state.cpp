#include "checkpoint_state.hpp"

#include <cmath>

namespace spinshear::engine::checkpoint_io {

namespace {

Drift drift_of(const DriftSeries& series) {
  return {series.block_sums(), series.pending()};
}

bool finite(const std::vector<double>& values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

Series series_of(const MeasurementState& m, const ContactValueState& c) {
  Series out;
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    out.levels[k] = m.blocking[k].levels();
    out.drift[k] = drift_of(m.drift[k]);
  }
  out.g0 = m.g0_blocking.levels();
  out.g0_drift = drift_of(m.g0_drift);
  out.ladder_counts = c.counts;
  for (std::size_t k = 0; k < kRungs; ++k) {
    out.ladder_levels[k] = c.blocking[k].levels();
    out.ladder_drift[k] = drift_of(c.drift[k]);
  }
  out.ladder_evaluations = c.evaluations;
  return out;
}

void validate(const EngineState& s, const Series& series, const MeasurementState& m,
              const Simulation& simulation) {
  const auto& levels = series.levels;
  const Levels& g0 = series.g0;
  const std::size_t n = simulation.size();
  const double length = simulation.box().length();
  bool fields_finite = true;
  s.particles.for_each_field([&](const std::vector<double>& v) { fields_finite &= finite(v); });
  if (!fields_finite) corrupt("a particle field holds a value that is not finite");
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (!(s.particles.x[i] >= 0.0 && s.particles.x[i] < length && s.particles.y[i] >= 0.0 &&
          s.particles.y[i] < length))
      corrupt("disk " + std::to_string(i) + " lies outside the box");
  if (!finite(s.peculiar_dx) || !finite(s.peculiar_dy) || !std::isfinite(s.max_peculiar_sq) ||
      s.max_peculiar_sq < 0.0)
    corrupt("the list's displacements are not finite");
  if (s.list_build_step > s.step) corrupt("the list was built after the checkpoint's step");
  if (!finite(s.history.values)) corrupt("the contacts' memory is not finite");
  for (const OpenCollision& c : s.open_collisions)
    if (!(c.i < c.j && c.j < n && c.first_step <= s.step && std::isfinite(c.max_overlap) &&
          c.max_overlap >= 0.0 && std::isfinite(c.friction_work) && std::isfinite(c.normal_work)))
      corrupt("an open collision is out of range");
  for (std::int32_t slot : s.free_slots)
    if (slot < 0 || static_cast<std::size_t>(slot) >= s.open_collisions.size())
      corrupt("a free collision slot is out of range");
  for (std::int32_t slot : s.pair_slot)
    if (slot < -1) corrupt("a collision slot is out of range");
  auto check_levels = [](const Levels& l, const std::string& what) {
    for (const OnlineBlocking::Level& level : l)
      if (!std::isfinite(level.sum) || !std::isfinite(level.sum_sq) ||
          !std::isfinite(level.pending) || level.sum_sq < 0.0)
        corrupt("the blocking sums of " + what + " are not finite");
  };
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    const std::string observable(name(static_cast<Observable>(k)));
    check_levels(levels[k], observable);
    const std::uint64_t count = levels[k].empty() ? 0 : levels[k][0].count;
    if (count != m.samples)
      corrupt(observable + " has " + std::to_string(count) + " samples, the window " +
              std::to_string(m.samples));
  }
  check_levels(g0, "g0");
  if ((g0.empty() ? 0 : g0[0].count) != m.gr_samples || m.gr_samples > m.samples)
    corrupt("the g(r) samples do not add up");
  if (!std::isfinite(m.max_overlap) || m.max_overlap < 0.0 || !finite(m.profile_vx) ||
      !finite(m.profile_omega) || !finite(m.profile_count) || !finite(m.profile_area))
    corrupt("the measurement's sums are not finite");
  // A drift series holds at most the window's samples (fewer when the window began from a
  // checkpoint without them), in fewer than 2 kBlocks blocks of a power-of-two length.
  auto check_drift = [](const Drift& d, std::uint64_t most, const std::string& what) {
    const DriftSeries::Pending& p = d.pending;
    if (!finite(d.block_sums) || !std::isfinite(p.sum) || p.block_length == 0 ||
        (p.block_length & (p.block_length - 1)) != 0 || p.count >= p.block_length ||
        d.block_sums.size() >= 2 * DriftSeries::kBlocks ||
        d.block_sums.size() * p.block_length + p.count > most)
      corrupt("the drift series of " + what + " does not fit its window");
  };
  for (std::size_t k = 0; k < kObservableCount; ++k)
    check_drift(series.drift[k], m.samples, std::string(name(static_cast<Observable>(k))));
  check_drift(series.g0_drift, m.gr_samples, "g0_fit");
  if (series.ladder_evaluations > m.gr_samples)
    corrupt("the contact ladder has more evaluations than the window's g(r) samples");
  for (std::size_t k = 0; k < kRungs; ++k) {
    const std::string rung = "the contact ladder's rung " + std::to_string(k);
    check_levels(series.ladder_levels[k], rung);
    const Levels& l = series.ladder_levels[k];
    if ((l.empty() ? 0 : l[0].count) > series.ladder_evaluations)
      corrupt(rung + " has more values than the ladder's evaluations");
    check_drift(series.ladder_drift[k], series.ladder_evaluations, rung);
  }
}

}  // namespace spinshear::engine::checkpoint_io
