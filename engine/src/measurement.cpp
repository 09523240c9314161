#include "spinshear/engine/measurement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pair_search.hpp"
#include "spinshear/engine/bond_order.hpp"
#include "spinshear/engine/neighbour_list.hpp"
#include "vector_targets.hpp"

namespace spinshear::engine {

namespace {
constexpr std::array<std::string_view, kObservableCount> kNames = {"sigma_xx_kinetic",
                                                                   "sigma_xy_kinetic",
                                                                   "sigma_yx_kinetic",
                                                                   "sigma_yy_kinetic",
                                                                   "sigma_xx_contact",
                                                                   "sigma_xy_contact",
                                                                   "sigma_yx_contact",
                                                                   "sigma_yy_contact",
                                                                   "sigma_plus",
                                                                   "sigma_minus",
                                                                   "sigma_plus_kinetic",
                                                                   "sigma_plus_contact",
                                                                   "sigma_minus_kinetic",
                                                                   "sigma_minus_contact",
                                                                   "pressure",
                                                                   "pressure_kinetic",
                                                                   "pressure_contact",
                                                                   "T_t",
                                                                   "T_r",
                                                                   "omega_mean",
                                                                   "R",
                                                                   "Phi",
                                                                   "dissipation",
                                                                   "Z",
                                                                   "energy_balance_residual",
                                                                   "spin_balance_residual",
                                                                   "psi6_local",
                                                                   "psi6_global",
                                                                   "crystalline_fraction",
                                                                   "dissipation_normal",
                                                                   "dissipation_halfstep"};
constexpr std::array<std::string_view, kObservableCount> kUnits = {
    "m/t^2", "m/t^2",   "m/t^2",   "m/t^2", "m/t^2", "m/t^2", "m/t^2", "m/t^2",
    "m/t^2", "m/t^2",   "m/t^2",   "m/t^2", "m/t^2", "m/t^2", "m/t^2", "m/t^2",
    "m/t^2", "a^2/t^2", "a^2/t^2", "1/t",   "1/t",   "m/t^3", "m/t^3", "1",
    "m/t^3", "m/t^2",   "1",       "1",     "1",     "m/t^3", "m/t^3"};
}  // namespace

std::string_view name(Observable o) {
  return kNames[static_cast<std::size_t>(o)];
}
std::string_view unit(Observable o) {
  return kUnits[static_cast<std::size_t>(o)];
}

namespace {
// The kinetic sums of a sample (physics.md §6): Σ m C_x², Σ m C_x C_y, Σ m C_y², Σ I W², the
// mean spin and, for the energy books, nothing else. For the seed's disks the masses and
// inertias are constants and the mean is the plain mean (bitwise the seed's books); for disks
// of several sizes the peculiar velocity is taken about the centre-of-mass velocity and the
// mean spin is the inertia-weighted one, ⟨ω⟩ = Σ I_i ω_i / Σ I_i, the spin that the torque's
// power −τ̃ Σ I_i ω_i sees, so that Φ = σ_+ γ̇ + 2 σ_− R still holds (physics.md §12).
struct KineticSums {
  double cxx = 0, cxy = 0, cyy = 0, w2 = 0, mean_omega = 0, inertia = 0;
};

KineticSums kinetic_sums(const Particles& p, double gamma_dot, double half_length) {
  const std::size_t n = p.size();
  KineticSums k;
  if (p.monodisperse()) {
    double mean_cx = 0, mean_cy = 0, mean_omega = 0;
    for (std::size_t i = 0; i < n; ++i) {
      mean_cx += p.vx[i] - gamma_dot * (p.y[i] - half_length);
      mean_cy += p.vy[i];
      mean_omega += p.omega[i];
    }
    const double inverse_n = 1.0 / static_cast<double>(n);
    mean_cx *= inverse_n;
    mean_cy *= inverse_n;
    mean_omega *= inverse_n;
    for (std::size_t i = 0; i < n; ++i) {
      const double cx = p.vx[i] - gamma_dot * (p.y[i] - half_length) - mean_cx;
      const double cy = p.vy[i] - mean_cy;
      k.cxx += cx * cx;
      k.cxy += cx * cy;
      k.cyy += cy * cy;
      const double w = p.omega[i] - mean_omega;
      k.w2 += w * w;
    }
    k.cxx *= kMass;
    k.cxy *= kMass;
    k.cyy *= kMass;
    k.w2 *= kInertia;
    k.mean_omega = mean_omega;
    k.inertia = kInertia * static_cast<double>(n);
    return k;
  }
  double mass = 0, inertia = 0, px = 0, py = 0, spin = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = p.mass_of(i), moment = p.inertia_of(i);
    mass += m;
    inertia += moment;
    px += m * (p.vx[i] - gamma_dot * (p.y[i] - half_length));
    py += m * p.vy[i];
    spin += moment * p.omega[i];
  }
  const double mean_cx = px / mass, mean_cy = py / mass, mean_omega = spin / inertia;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = p.mass_of(i);
    const double cx = p.vx[i] - gamma_dot * (p.y[i] - half_length) - mean_cx;
    const double cy = p.vy[i] - mean_cy;
    k.cxx += m * cx * cx;
    k.cxy += m * cx * cy;
    k.cyy += m * cy * cy;
    const double w = p.omega[i] - mean_omega;
    k.w2 += p.inertia_of(i) * w * w;
  }
  k.mean_omega = mean_omega;
  k.inertia = inertia;
  return k;
}
}  // namespace

Sample take_sample(const Simulation& simulation, const ContactSums& sums, SampleParts parts) {
  const Particles& p = simulation.particles();
  const LeesEdwardsBox& box = simulation.box();
  const Scene& scene = simulation.scene();
  const std::size_t n = p.size();
  const double area = box.area(), half_length = 0.5 * box.length();
  const double gamma_dot = box.gamma_dot();
  const double inverse_n = 1.0 / static_cast<double>(n);
  // Peculiar velocity C = c − γ̇ (y − L/2) x̂, then minus its mean (§6).
  const KineticSums k = kinetic_sums(p, gamma_dot, half_length);

  Sample s;
  s.step = simulation.step_count();
  s.time = box.time(s.step);
  s.strain = box.strain(s.step);
  s.max_overlap = sums.max_overlap;
  auto set = [&s](Observable o, double v) { s.values[static_cast<std::size_t>(o)] = v; };
  using O = Observable;
  // σ^(k)_ji = −(1/A) Σ m C_j C_i
  const double kxx = -k.cxx / area, kxy = -k.cxy / area, kyy = -k.cyy / area;
  const auto& c = sums.stress_sum;
  const double sxx = c[0][0] / area, sxy = c[0][1] / area, syx = c[1][0] / area,
               syy = c[1][1] / area;
  set(O::sigma_xx_kinetic, kxx);
  set(O::sigma_xy_kinetic, kxy);
  set(O::sigma_yx_kinetic, kxy);
  set(O::sigma_yy_kinetic, kyy);
  set(O::sigma_xx_contact, sxx);
  set(O::sigma_xy_contact, sxy);
  set(O::sigma_yx_contact, syx);
  set(O::sigma_yy_contact, syy);
  const double plus_k = kxy, minus_k = 0.0;
  const double plus_c = 0.5 * (syx + sxy), minus_c = 0.5 * (syx - sxy);
  set(O::sigma_plus_kinetic, plus_k);
  set(O::sigma_minus_kinetic, minus_k);
  set(O::sigma_plus_contact, plus_c);
  set(O::sigma_minus_contact, minus_c);
  const double sigma_plus = plus_k + plus_c, sigma_minus = minus_k + minus_c;
  set(O::sigma_plus, sigma_plus);
  set(O::sigma_minus, sigma_minus);
  const double p_k = -0.5 * (kxx + kyy), p_c = -0.5 * (sxx + syy);
  set(O::pressure_kinetic, p_k);
  set(O::pressure_contact, p_c);
  set(O::pressure, p_k + p_c);
  set(O::T_t, 0.5 * (k.cxx + k.cyy) / kMass * inverse_n);  // T_t = Σ m C·C / (2 N m_a)
  set(O::T_r, k.w2 / kMass * inverse_n);                   // T_r = Σ I W² / (N m_a)
  set(O::omega_mean, k.mean_omega);
  const double mismatch = 0.5 * gamma_dot + k.mean_omega;  // R = γ̇/2 + ⟨ω⟩ (§4)
  set(O::R, mismatch);
  const double phi = sigma_plus * gamma_dot + 2.0 * sigma_minus * mismatch;
  // D: the work friction takes from the disks less what its springs store (physics.md §12).
  const double dissipation = (sums.friction_work_sum - sums.spring_energy_change / box.dt()) / area;
  set(O::Phi, phi);
  set(O::dissipation, dissipation);
  set(O::Z, 2.0 * static_cast<double>(sums.contacts) * inverse_n);
  const double dissipation_normal = sums.normal_work_sum / area;
  // |f| |ξ_t| is friction's power only where friction always slides (Coulomb); with the spring
  // it also counts the work a sticking spring stores (docs/engine.md): not an estimate of D.
  set(O::dissipation_halfstep, sums.friction_power_sum / area);
  set(O::dissipation_normal, dissipation_normal);
  set(O::energy_balance_residual, phi - dissipation - dissipation_normal);
  // σ_− = −(τ̃ / 2A) Σ I_i in a steady state (§6): n I τ̃ / 2 for the seed's disks.
  set(O::spin_balance_residual, sigma_minus + 0.5 * (k.inertia / area) * scene.tau);
  if (parts == SampleParts::without_structure) return s;
  set_structure(s, bond_order(simulation));  // structure of the dense states (§6)
  return s;
}

void set_structure(Sample& sample, const BondOrder& order) {
  sample.values[static_cast<std::size_t>(Observable::psi6_local)] = order.local;
  sample.values[static_cast<std::size_t>(Observable::psi6_global)] = order.global;
  sample.values[static_cast<std::size_t>(Observable::crystalline_fraction)] =
      order.crystalline_fraction;
}

namespace {
// With sizes, the pair search covers the scaled distance 2a r / (r_i + r_j) < gr_range by
// reaching r < gr_range r_max / a.
double gr_reach(const Simulation& simulation) {
  const Particles& p = simulation.particles();
  return p.monodisperse() ? 1.0 : p.max_radius() / kRadius;
}

// The pair search needs three cells of side gr_range (times the reach) across the box.
double pair_search_range(const Simulation& simulation, double gr_range) {
  return std::min(gr_range,
                  simulation.box().length() / (3.0 * gr_reach(simulation)) * (1.0 - 1e-9));
}

// Σ_{i<j} ((r_i + r_j)/2a)² = ((N − 2) Σ r² + (Σ r)²) / 4 in units of a: the ideal gas's pairs
// in a scaled shell (physics.md §12), N(N − 1)/2 for the seed's disks.
double pair_weight(const Simulation& simulation) {
  const Particles& p = simulation.particles();
  const double n = static_cast<double>(simulation.size());
  if (p.monodisperse()) return 0.5 * n * (n - 1.0);
  double s1 = 0, s2 = 0;
  for (double r : p.radius) {
    s1 += r / kRadius;
    s2 += (r / kRadius) * (r / kRadius);
  }
  return ((n - 2.0) * s2 + s1 * s1) / 4.0;
}
}  // namespace

Measurement::Measurement(const Simulation& simulation, const MeasurementOptions& options)
    : options_(options),
      contact_(pair_search_range(simulation, options.gr_range), pair_weight(simulation),
               simulation.box().area()),
      length_(simulation.box().length()),
      gamma_dot_(simulation.box().gamma_dot()),
      particle_count_(simulation.size()),
      sized_(!simulation.particles().monodisperse()),
      pair_weight_(pair_weight(simulation)) {
  options_.gr_range = pair_search_range(simulation, options_.gr_range);
  const auto bins = static_cast<std::size_t>(std::ceil(options_.gr_range / options_.gr_bin_width));
  state_.gr_counts.assign(bins, 0);
  const auto profile_bins = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::round(length_ / options_.profile_bin_width)));
  state_.profile_vx.assign(profile_bins, 0.0);
  state_.profile_omega.assign(profile_bins, 0.0);
  state_.profile_count.assign(profile_bins, 0.0);
  if (sized_) state_.profile_area.assign(profile_bins, 0.0);
}

void Measurement::restore(MeasurementState state, ContactValueState contact) {
  if (state.gr_counts.size() != state_.gr_counts.size() ||
      state.profile_vx.size() != state_.profile_vx.size() ||
      state.profile_omega.size() != state_.profile_vx.size() ||
      state.profile_count.size() != state_.profile_vx.size() ||
      state.profile_area.size() != state_.profile_area.size())
    throw std::invalid_argument("the measurement state has bins of other measurement options");
  ContactValueEstimator restored = contact_;
  restored.restore(std::move(contact));
  state_ = std::move(state);
  contact_ = std::move(restored);
}

void Measurement::add(const Sample& sample, const Simulation& simulation) {
  add_values(sample);
  add_profile(simulation.particles());
}

void Measurement::add_values(const Sample& sample) {
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    state_.blocking[k].add(sample.values[k]);
    state_.drift[k].add(sample.values[k]);
  }
  ++state_.samples;
  state_.max_overlap = std::max(state_.max_overlap, sample.max_overlap);
}

void Measurement::add_profile(const Particles& p) {
  const double bins = static_cast<double>(state_.profile_vx.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    auto b = static_cast<std::size_t>(p.y[i] / length_ * bins);
    b = std::min(b, state_.profile_vx.size() - 1);
    state_.profile_vx[b] += p.vx[i];
    state_.profile_omega[b] += p.omega[i];
    state_.profile_count[b] += 1.0;
    if (sized_) state_.profile_area[b] += M_PI * p.radius[i] * p.radius[i];
  }
}

void Measurement::add_pair_distribution(const Simulation& simulation) {
  add_pair_counts(count_pairs(simulation.particles(), simulation.box(), simulation.offset(),
                              simulation.step_count(), simulation.vector_path()));
}

Measurement::PairCounts Measurement::count_pairs(const Particles& by_id, const LeesEdwardsBox& box,
                                                 double offset, std::uint64_t step,
                                                 VectorPath path) const {
  PairCounts counts;
  counts.bins.assign(state_.gr_counts.size(), 0);
  counts.ladder = ContactValueEstimator::empty_evaluation();
  if (sized_)
    sized_pair_counts(by_id, box, offset, step, counts);
  else
    pair_counts(by_id, box, offset, path, counts);
  return counts;
}

void Measurement::add_pair_counts(const PairCounts& pairs) {
  const std::vector<std::uint64_t>& counts = pairs.bins;
  if (counts.size() != state_.gr_counts.size())
    throw std::invalid_argument("pair counts of another g(r) binning");
  for (std::size_t b = 0; b < counts.size(); ++b) state_.gr_counts[b] += counts[b];
  ++state_.gr_samples;
  contact_.add_evaluation(pairs.ladder);
  const double fixed_window =
      contact_value(normalise(counts, 1), options_.gr_bin_width, options_.g0_fit_width);
  state_.g0_blocking.add(fixed_window);
  state_.g0_drift.add(fixed_window);
}

namespace {
// The bins of g(r) of the pairs' squared distances, and into `near` (in their order) the
// distances within the contact ladder's widest window, which are counted: the distance is the
// square root of the squared one, as the ladder itself takes it. Elementwise and compiled for
// each vector path (docs/engine.md, vector paths): the same bits on all of them.
[[gnu::always_inline]] inline std::size_t gr_bins_body(std::size_t count,
                                                       const double* __restrict r_sq,
                                                       double bin_width,
                                                       std::uint32_t* __restrict bins,
                                                       double* __restrict near) {
  std::size_t kept = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double r = std::sqrt(r_sq[k]);
    bins[k] = static_cast<std::uint32_t>(r / bin_width);
    const double x = r - 2.0 * kRadius;
    near[kept] = r;
    kept += (x >= 0.0 && x < ContactLadder::kWidestWindow) ? 1 : 0;
  }
  return kept;
}
#define SPINSHEAR_GR_BINS(suffix, target)                                                      \
  target std::size_t gr_bins_##suffix(std::size_t count, const double* r_sq, double bin_width, \
                                      std::uint32_t* bins, double* near) {                     \
    return gr_bins_body(count, r_sq, bin_width, bins, near);                                   \
  }
SPINSHEAR_FOR_EACH_VECTOR_PATH(SPINSHEAR_GR_BINS)
#undef SPINSHEAR_GR_BINS

std::size_t gr_bins(VectorPath path, std::size_t count, const double* r_sq, double bin_width,
                    std::uint32_t* bins, double* near) {
#if defined(__x86_64__)
  if (path == VectorPath::avx512) return gr_bins_avx512(count, r_sq, bin_width, bins, near);
  if (path == VectorPath::avx2) return gr_bins_avx2(count, r_sq, bin_width, bins, near);
#endif
  (void)path;
  return gr_bins_baseline(count, r_sq, bin_width, bins, near);
}
}  // namespace

void Measurement::pair_counts(const Particles& p, const LeesEdwardsBox& box, double delta,
                              VectorPath path, PairCounts& pairs) const {
  // One cell pass over the pairs within gr_range (pair_search.hpp): the counts are integers, so
  // they do not depend on the order the pairs come in. The pass keeps the squared distances
  // without a branch; their bins follow in one loop, whose square roots and divisions are
  // independent of each other.
  pair_search::Scratch& scratch = pair_search::thread_scratch();
  pair_search::make_grid(scratch.grid, p, box.length(), options_.gr_range, scratch.cell);
  const pair_search::CellGrid& grid = scratch.grid;
  const double range_sq = options_.gr_range * options_.gr_range;
  const double* const x = grid.x.data();
  const double* const y = grid.y.data();
  thread_local std::vector<double> kept;
  std::size_t found = 0;
  auto room = [&](std::size_t more) {
    if (kept.size() < found + more) kept.resize(2 * (found + more) + 1024);
    return kept.data();
  };
  auto strip = [&](std::uint32_t a, std::uint32_t begin, std::uint32_t end, double shift) {
    double* const r_sq = room(end - begin);
    const double xa = x[a], ya = y[a];
    for (std::uint32_t b = begin; b < end; ++b) {
      const double dx = (x[b] - xa) + shift, dy = y[b] - ya;
      const double d_sq = dx * dx + dy * dy;
      r_sq[found] = d_sq;
      found += d_sq < range_sq ? 1 : 0;
    }
  };
  auto imaged = [&](std::uint32_t a, std::uint32_t begin, std::uint32_t end) {
    double* const r_sq = room(end - begin);
    for (std::uint32_t b = begin; b < end; ++b) {
      const Separation s = box.minimum_image(x[b] - x[a], y[b] - y[a], delta);
      const double d_sq = s.dx * s.dx + s.dy * s.dy;
      r_sq[found] = d_sq;
      found += d_sq < range_sq ? 1 : 0;
    }
  };
  pair_search::for_each_strip(grid, box.length(), delta, strip, imaged);
  thread_local std::vector<std::uint32_t> bins;
  thread_local std::vector<double> near;
  bins.resize(found);
  near.resize(found);
  const std::size_t near_count =
      gr_bins(path, found, kept.data(), options_.gr_bin_width, bins.data(), near.data());
  std::vector<std::uint64_t>& counts = pairs.bins;
  for (std::size_t k = 0; k < found; ++k)
    if (bins[k] < counts.size()) ++counts[bins[k]];
  // The contact value's ladder counts the same pairs (integers too: any order); only those
  // within its widest window reach it, without a branch per pair that most would leave.
  for (std::size_t k = 0; k < near_count; ++k)
    ContactValueEstimator::count_pair(pairs.ladder, near[k]);
}

void Measurement::sized_pair_counts(const Particles& p, const LeesEdwardsBox& box, double delta,
                                    std::uint64_t step, PairCounts& pairs) const {
  // Disks of several sizes (physics.md §12): the scaled distance 2a r / (r_i + r_j) < gr_range
  // needs r < gr_range r_max / a, so the pairs come from a neighbour list at that reach.
  NeighbourList list(options_.gr_range * p.max_radius() / kRadius, 0.0);
  list.build(p, box, delta, step);
  std::vector<std::uint64_t>& counts = pairs.bins;
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const std::uint32_t i = list.first()[k], j = list.second()[k];
    const Separation s = box.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
    const double distance =
        std::sqrt(s.dx * s.dx + s.dy * s.dy) * 2.0 * kRadius / (p.radius[i] + p.radius[j]);
    const auto bin = static_cast<std::size_t>(distance / options_.gr_bin_width);
    if (bin < counts.size()) ++counts[bin];
    ContactValueEstimator::count_pair(pairs.ladder, distance);
  }
}

std::vector<double> Measurement::normalise(const std::vector<std::uint64_t>& counts,
                                           std::uint64_t samples) const {
  // Ideal gas: the pairs spread uniformly over the area A = L² (§6); a pair of sizes r_i, r_j
  // has its scaled shell [x0, x1) at the distances ((r_i + r_j)/2a) [x0, x1).
  const double pairs = pair_weight_;
  std::vector<double> g(counts.size(), 0.0);
  for (std::size_t b = 0; b < counts.size(); ++b) {
    const double r0 = static_cast<double>(b) * options_.gr_bin_width,
                 r1 = r0 + options_.gr_bin_width;
    const double ideal =
        pairs * M_PI * (r1 * r1 - r0 * r0) / (length_ * length_) * static_cast<double>(samples);
    g[b] = ideal > 0 ? static_cast<double>(counts[b]) / ideal : 0.0;
  }
  return g;
}

double Measurement::contact_value(const std::vector<double>& g, double bin_width,
                                  double fit_width) {
  // Least-squares line through the bins whose centres lie in [2a, 2a + w], evaluated at 2a.
  double s = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t b = 0; b < g.size(); ++b) {
    const double centre = (static_cast<double>(b) + 0.5) * bin_width;
    if (centre < 2.0 * kRadius || centre > 2.0 * kRadius + fit_width) continue;
    const double u = centre - 2.0 * kRadius;
    s += 1;
    sx += u;
    sy += g[b];
    sxx += u * u;
    sxy += u * g[b];
  }
  if (s < 2) return s == 1 ? sy : 0.0;
  const double slope = (s * sxy - sx * sy) / (s * sxx - sx * sx);
  return (sy - slope * sx) / s;
}

Summary Measurement::summary() const {
  Summary out;
  const MeasurementState& m = state_;
  // A series restored from a checkpoint that did not hold its blocks is only part of the
  // window: it is not tested.
  auto with_drift = [](BlockEstimate e, const DriftSeries& series) {
    if (series.count() == e.samples) e.drift = series.test();
    return e;
  };
  for (std::size_t k = 0; k < kObservableCount; ++k)
    out.observables[k] = with_drift(m.blocking[k].estimate(), m.drift[k]);
  out.g0_fit = with_drift(m.g0_blocking.estimate(), m.g0_drift);
  out.g0_fit_width = options_.g0_fit_width;
  out.g0_window = contact_.choose();
  out.g0 = contact_.estimate(out.g0_window.rung);
  if (contact_.evaluations() != m.gr_samples) {
    out.g0 = BlockEstimate{};
    out.g0.mean = out.g0.standard_error = std::numeric_limits<double>::quiet_NaN();
  }
  out.samples = m.samples;
  out.gr_samples = m.gr_samples;
  out.max_overlap = m.max_overlap;
  if (m.gr_samples > 0) {
    out.gr_g = normalise(m.gr_counts, m.gr_samples);
    for (std::size_t b = 0; b < m.gr_counts.size(); ++b)
      out.gr_r.push_back((static_cast<double>(b) + 0.5) * options_.gr_bin_width);
  }
  const double bins = static_cast<double>(m.profile_vx.size());
  const double bin_height = length_ / bins;
  double deviation_sq = 0;
  std::size_t used = 0;
  for (std::size_t b = 0; b < m.profile_vx.size(); ++b) {
    ProfileBin bin;
    bin.y_centre = (static_cast<double>(b) + 0.5) * bin_height;
    bin.affine_velocity_x = gamma_dot_ * (bin.y_centre - 0.5 * length_);
    if (m.profile_count[b] > 0) {
      bin.velocity_x = m.profile_vx[b] / m.profile_count[b];
      bin.omega = m.profile_omega[b] / m.profile_count[b];
      if (gamma_dot_ > 0) {
        const double d = (bin.velocity_x - bin.affine_velocity_x) / (0.5 * gamma_dot_ * length_);
        deviation_sq += d * d;
        ++used;
      }
    }
    if (m.samples > 0 && !sized_)
      bin.nu = m.profile_count[b] * M_PI * kRadius * kRadius /
               (bin_height * length_ * static_cast<double>(m.samples));
    else if (m.samples > 0)
      bin.nu = m.profile_area[b] / (bin_height * length_ * static_cast<double>(m.samples));
    out.profile.push_back(bin);
  }
  // Without shear there is no affine profile to deviate from: NaN, not a 0 divided by γ̇ = 0.
  out.profile_deviation = used > 0 ? std::sqrt(deviation_sq / static_cast<double>(used))
                                   : std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace spinshear::engine
