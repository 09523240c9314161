// Hand-made run records for the analysis's tests: summaries in raw and Bagnold units, a measured
// run at a state with given temperatures, g0, R and stresses, and collisions of a known mean β.
#pragma once

#include <cmath>
#include <string>

#include "spinshear/analysis/campaign.hpp"

namespace spinshear::test_support {

// One summary in raw and Bagnold units (γ̇^power scaling).
inline void put_summary(analysis::RunRecord& r, const std::string& name, double mean, double error,
                        int bagnold_power) {
  analysis::SummaryValue v;
  v.raw = {mean, error};
  const double scale = std::pow(r.gamma_dot, -bagnold_power);
  v.bagnold = {mean * scale, error * scale};
  v.blocks = 32;
  v.converged = true;
  r.summaries[name] = v;
}

// A measured run at (ν, μ, γ̇, τ̃) with the given temperatures, g0, R and stresses.
inline analysis::RunRecord hand_run(const std::string& id, double nu, double mu, double gamma_dot,
                                    double tau, double T_t, double T_r, double g0, double R,
                                    double sigma_plus, double sigma_minus) {
  analysis::RunRecord r;
  r.run_id = id;
  r.file = "memory";
  r.particles = 89;
  r.nu = nu;
  r.nu_requested = nu;
  r.mu = mu;
  r.gamma_dot = gamma_dot;
  r.tau = tau;
  r.tau_scaled = tau / (gamma_dot * gamma_dot);
  r.box = 20;
  r.dt = 0.01;
  r.friction_rule = "capped";
  // The state the store's runs columns give (what the analysis groups runs by).
  r.state = {{"nu_requested", nu},     {"mu", mu},
             {"gamma_dot", gamma_dot}, {"tau", tau},
             {"box", r.box},           {"dt", r.dt},
             {"restitution", 1.0},     {"friction_rule", r.friction_rule}};
  r.status = spinshear::schema::RunStatus::complete;
  put_summary(r, "T_t", T_t, 0.02 * T_t, 2);
  put_summary(r, "T_r", T_r, 0.02 * T_r, 2);
  put_summary(r, "g0", g0, 0.05, 0);
  put_summary(r, "R", R, 0.02 * gamma_dot, 1);
  put_summary(r, "sigma_plus", sigma_plus, 0.03 * sigma_plus, 2);
  put_summary(r, "sigma_plus_contact", 0.9 * sigma_plus, 0.03 * sigma_plus, 2);
  put_summary(r, "sigma_plus_kinetic", 0.1 * sigma_plus, 0.003 * sigma_plus, 2);
  put_summary(r, "sigma_minus", sigma_minus, 0.03 * std::abs(sigma_minus) + 1e-9, 2);
  put_summary(r, "pressure", 3 * sigma_plus, 0.1 * sigma_plus, 2);
  put_summary(r, "pressure_contact", 2.8 * sigma_plus, 0.1 * sigma_plus, 2);
  put_summary(r, "Phi", sigma_plus * gamma_dot + 2 * sigma_minus * R, 0.03 * sigma_plus * gamma_dot,
              3);
  put_summary(r, "dissipation", sigma_plus * gamma_dot + 2 * sigma_minus * R,
              0.03 * sigma_plus * gamma_dot, 3);
  return r;
}

// Collisions whose every ϑ bin has mean β = `beta`: then β̄ = beta exactly.
inline analysis::RunCollisions collisions_with_mean_roughness(double beta) {
  analysis::RunCollisions c;
  c.angle_bins.resize(6);
  for (std::size_t b = 0; b < 6; ++b) {
    c.angle_bins[b] = {100 + 10 * b, 90 + 10 * b, beta,
                       0.04 * (90.0 + 10.0 * static_cast<double>(b))};
    c.total += c.angle_bins[b].angle_count;
    c.incomplete += c.angle_bins[b].angle_count - c.angle_bins[b].roughness_count;
  }
  c.interference = {{0, 300}, {1, 500}, {2, 60}};
  return c;
}

}  // namespace spinshear::test_support
