#include "spinshear/engine/measurement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pair_search.hpp"
#include "spinshear/engine/bond_order.hpp"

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

Sample take_sample(const Simulation& simulation, const ContactSums& sums, SampleParts parts) {
  const Particles& p = simulation.particles();
  const LeesEdwardsBox& box = simulation.box();
  const Scene& scene = simulation.scene();
  const std::size_t n = p.size();
  const double area = box.area(), half_length = 0.5 * box.length();
  const double gamma_dot = box.gamma_dot();

  // Peculiar velocity C = c − γ̇ (y − L/2) x̂, then minus its mean (§6).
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
  double cxx = 0, cxy = 0, cyy = 0, w2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double cx = p.vx[i] - gamma_dot * (p.y[i] - half_length) - mean_cx;
    const double cy = p.vy[i] - mean_cy;
    cxx += cx * cx;
    cxy += cx * cy;
    cyy += cy * cy;
    const double w = p.omega[i] - mean_omega;
    w2 += w * w;
  }

  Sample s;
  s.step = simulation.step_count();
  s.time = box.time(s.step);
  s.strain = box.strain(s.step);
  s.max_overlap = sums.max_overlap;
  auto set = [&s](Observable o, double v) { s.values[static_cast<std::size_t>(o)] = v; };
  using O = Observable;
  // σ^(k)_ji = −(1/A) Σ m C_j C_i
  const double kxx = -kMass * cxx / area, kxy = -kMass * cxy / area, kyy = -kMass * cyy / area;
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
  set(O::T_t, 0.5 * (cxx + cyy) * inverse_n);      // T_t = ⟨C·C⟩/2
  set(O::T_r, kInertia / kMass * w2 * inverse_n);  // T_r = (I/m) ⟨W²⟩
  set(O::omega_mean, mean_omega);
  const double mismatch = 0.5 * gamma_dot + mean_omega;  // R = γ̇/2 + ⟨ω⟩ (§4)
  set(O::R, mismatch);
  const double phi = sigma_plus * gamma_dot + 2.0 * sigma_minus * mismatch;
  const double dissipation = sums.friction_work_sum / area;
  set(O::Phi, phi);
  set(O::dissipation, dissipation);
  set(O::Z, 2.0 * static_cast<double>(sums.contacts) * inverse_n);
  const double dissipation_normal = sums.normal_work_sum / area;
  set(O::dissipation_halfstep, sums.friction_power_sum / area);
  set(O::dissipation_normal, dissipation_normal);
  set(O::energy_balance_residual, phi - dissipation - dissipation_normal);
  const double number_density = static_cast<double>(n) / area;
  set(O::spin_balance_residual, sigma_minus + 0.5 * number_density * kInertia * scene.tau);
  if (parts == SampleParts::without_structure) return s;
  const BondOrder order = bond_order(simulation);  // structure of the dense states (§6)
  set(O::psi6_local, order.local);
  set(O::psi6_global, order.global);
  set(O::crystalline_fraction, order.crystalline_fraction);
  return s;
}

Measurement::Measurement(const Simulation& simulation, const MeasurementOptions& options)
    : contact(std::min(options.gr_range, simulation.box().length() / 3.0 * (1.0 - 1e-9)),
              0.5 * static_cast<double>(simulation.size()) *
                  (static_cast<double>(simulation.size()) - 1.0),
              simulation.box().area()),
      options_(options),
      length_(simulation.box().length()),
      gamma_dot_(simulation.box().gamma_dot()),
      particle_count_(simulation.size()) {
  // The pair search needs three cells of side gr_range across the box.
  options_.gr_range = std::min(options_.gr_range, length_ / 3.0 * (1.0 - 1e-9));
  const auto bins = static_cast<std::size_t>(std::ceil(options_.gr_range / options_.gr_bin_width));
  gr_counts_.assign(bins, 0);
  const auto profile_bins = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::round(length_ / options_.profile_bin_width)));
  profile_vx_.assign(profile_bins, 0.0);
  profile_omega_.assign(profile_bins, 0.0);
  profile_count_.assign(profile_bins, 0.0);
}

void Measurement::add(const Sample& sample, const Simulation& simulation) {
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    blocking[k].add(sample.values[k]);
    drift[k].add(sample.values[k]);
  }
  ++samples_;
  max_overlap_ = std::max(max_overlap_, sample.max_overlap);
  const Particles& p = simulation.particles();
  const double bins = static_cast<double>(profile_vx_.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    auto b = static_cast<std::size_t>(p.y[i] / length_ * bins);
    b = std::min(b, profile_vx_.size() - 1);
    profile_vx_[b] += p.vx[i];
    profile_omega_[b] += p.omega[i];
    profile_count_[b] += 1.0;
  }
}

void Measurement::add_pair_distribution(const Simulation& simulation) {
  // One cell pass over the pairs within gr_range (pair_search.hpp): the counts are integers, so
  // they do not depend on the order the pairs come in. The pass keeps the squared distances
  // without a branch; their bins follow in one loop, whose square roots and divisions are
  // independent of each other.
  const Particles& p = simulation.particles();
  pair_search::Scratch& scratch = pair_search::thread_scratch();
  pair_search::make_grid(scratch.grid, p, simulation.box().length(), options_.gr_range,
                         scratch.cell);
  const pair_search::CellGrid& grid = scratch.grid;
  const LeesEdwardsBox& box = simulation.box();
  const double delta = simulation.offset();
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
  bins.resize(found);
  const double bin_width = options_.gr_bin_width;
  for (std::size_t k = 0; k < found; ++k)
    bins[k] = static_cast<std::uint32_t>(std::sqrt(kept[k]) / bin_width);
  std::vector<std::uint64_t> counts(gr_counts_.size(), 0);
  for (std::size_t k = 0; k < found; ++k)
    if (bins[k] < counts.size()) ++counts[bins[k]];
  // The contact value's ladder counts the same pairs (integers too: any order).
  contact.begin();
  for (std::size_t k = 0; k < found; ++k) contact.add_pair(std::sqrt(kept[k]));
  contact.end();
  for (std::size_t b = 0; b < counts.size(); ++b) gr_counts_[b] += counts[b];
  ++gr_samples_;
  const double fixed_window =
      contact_value(normalise(counts, 1), options_.gr_bin_width, options_.g0_fit_width);
  g0_blocking.add(fixed_window);
  g0_drift.add(fixed_window);
}

std::vector<double> Measurement::normalise(const std::vector<std::uint64_t>& counts,
                                           std::uint64_t samples) const {
  // Ideal gas: N(N−1)/2 pairs spread uniformly over the area A = L² (§6).
  const double n = static_cast<double>(particle_count_);
  const double pairs = 0.5 * n * (n - 1.0);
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
  // A series restored from a checkpoint that did not hold its blocks is only part of the
  // window: it is not tested.
  auto with_drift = [](BlockEstimate e, const DriftSeries& series) {
    if (series.count() == e.samples) e.drift = series.test();
    return e;
  };
  for (std::size_t k = 0; k < kObservableCount; ++k)
    out.observables[k] = with_drift(blocking[k].estimate(), drift[k]);
  out.g0_fit = with_drift(g0_blocking.estimate(), g0_drift);
  out.g0_fit_width = options_.g0_fit_width;
  out.g0_window = contact.choose();
  out.g0 = contact.estimate(out.g0_window.rung);
  if (contact.evaluations() != gr_samples_) {
    out.g0 = BlockEstimate{};
    out.g0.mean = out.g0.standard_error = std::numeric_limits<double>::quiet_NaN();
  }
  out.samples = samples_;
  out.gr_samples = gr_samples_;
  out.max_overlap = max_overlap_;
  if (gr_samples_ > 0) {
    out.gr_g = normalise(gr_counts_, gr_samples_);
    for (std::size_t b = 0; b < gr_counts_.size(); ++b)
      out.gr_r.push_back((static_cast<double>(b) + 0.5) * options_.gr_bin_width);
  }
  const double bins = static_cast<double>(profile_vx_.size());
  const double bin_height = length_ / bins;
  double deviation_sq = 0;
  std::size_t used = 0;
  for (std::size_t b = 0; b < profile_vx_.size(); ++b) {
    ProfileBin bin;
    bin.y_centre = (static_cast<double>(b) + 0.5) * bin_height;
    bin.affine_velocity_x = gamma_dot_ * (bin.y_centre - 0.5 * length_);
    if (profile_count_[b] > 0) {
      bin.velocity_x = profile_vx_[b] / profile_count_[b];
      bin.omega = profile_omega_[b] / profile_count_[b];
      if (gamma_dot_ > 0) {
        const double d = (bin.velocity_x - bin.affine_velocity_x) / (0.5 * gamma_dot_ * length_);
        deviation_sq += d * d;
        ++used;
      }
    }
    if (samples_ > 0)
      bin.nu = profile_count_[b] * M_PI * kRadius * kRadius /
               (bin_height * length_ * static_cast<double>(samples_));
    out.profile.push_back(bin);
  }
  // Without shear there is no affine profile to deviate from: NaN, not a 0 divided by γ̇ = 0.
  out.profile_deviation = used > 0 ? std::sqrt(deviation_sq / static_cast<double>(used))
                                   : std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace spinshear::engine
