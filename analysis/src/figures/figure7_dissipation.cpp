// Figure 7 (physics.md §11.7): per torque sweep, the dissipation function Φ̃ against −r with the
// fit A + B r² and Kanatani's Φ_K from the measured contact pressure.
#include "spinshear/analysis/kanatani.hpp"
#include "torque_sweeps.hpp"

namespace spinshear::analysis {

using namespace figure_tools;

Figure figure7(const Study& study) {
  auto [f, found] = start_sweep_figure(study, 6);
  if (found.empty()) return f;
  Table t = sweep_table(study, f);
  // With a dashpot (e < 1) the energy book has two sinks: Φ̃ = D̃ + D̃_n in a steady state.
  const bool with_dashpot = damped(study);
  t.column_with_error("Phi_tilde", "1", "dissipation function Phi / (m gamma_dot^3)");
  t.column_with_error("D_tilde", "1",
                      with_dashpot ? "friction power D / (m gamma_dot^3) (Phi~ = D~ + D_n~ in a "
                                     "steady state)"
                                   : "friction power D / (m gamma_dot^3) (equals Phi~ in a steady "
                                     "state)");
  if (with_dashpot) {
    t.column_with_error("D_n_tilde", "1",
                        "power of the normal dashpot D_n / (m gamma_dot^3) (0 at e = 1)");
    t.column_with_error("dashpot_share", "1", "D_n~ / Phi~: the dashpot's share of the total");
  }
  t.column_with_error("Phi_fit", "1",
                      "A + B r^2 at the point's r (error from the fit's covariance)");
  t.column_with_error("p_contact_tilde", "1", "measured contact pressure p_c / (m gamma_dot^2)");
  t.column_with_error("Phi_K_tilde", "1", "Kanatani: sqrt(2d) mu p~_c sqrt(1/8 + r^2)");
  t.column_with_error("Phi_K_over_Phi", "1", "Phi_K~ / Phi~ (errors combined as independent)");
  t.column_with_error("Phi_K_over_D", "1",
                      "Phi_K~ / D~, Kanatani's friction power over the measured one (errors "
                      "combined as independent): 1 where the sliding-contact picture holds");
  t.notes = f.notes;
  // What Φ_K is, so that its distance from Φ is read as the theory's, not as a bug (§10).
  t.notes.push_back(
      "Phi_K = sqrt(2d) mu p_c omega_hat (physics.md §10) is the friction power of contacts that "
      "all slide at the Coulomb limit |f| = mu f_n with the affine slip of the mean fields, "
      "2a (R - (gamma_dot/2) cos 2theta) in 2D, whose rms over isotropic contact directions is "
      "2a omega_hat; sum(f_n) a / A = p_c, the measured contact pressure (g0 and nu enter "
      "through it). It leaves out the slip of the velocity and spin fluctuations (dominant in "
      "dilute, kinetic flow), contacts that stick or roll (|f| < mu f_n) and an anisotropic "
      "fabric. In a steady state Phi~ = D~ + D_n~: the friction power D~ and the power of the "
      "normal dashpot D_n~ (0 at e = 1, where Phi~ = D~). Phi_K predicts the friction power D~ "
      "alone and is compared with it (Phi_K_over_D); it is a prediction, not a fit.");
  t.notes.push_back(
      "D~ / (mu p~_c) is the measured slip per unit of Coulomb force that Phi_K takes to be "
      "2 (1/8 + r^2)^(1/2); Phi_K_over_D is the ratio of the two.");
  PlotSpec plot;
  plot.title = "Dissipation function Φ̃ = Φ/(m" + std::string(kGammaDot) + "³), Φ = σ_+" +
               kGammaDot + " + 2σ_{−}R";
  plot.columns = std::min<std::size_t>(found.size(), 2);
  for (const SeriesAnalysis* a : found) {
    if (a->dissipation) {
      const auto& c = *a->dissipation;
      t.notes.push_back(series_text(*a) + ": Phi~ = A + B r^2 with A = " + significant(c.A, 6) +
                        " +- " + significant(c.A_error, 6) + ", B = " + significant(c.B, 6) +
                        " +- " + significant(c.B_error, 6) +
                        ", chi2/dof = " + significant(c.fit.reduced_chi_squared(), 6));
    } else {
      t.notes.push_back(series_text(*a) + ": no fit of Phi~: " + a->fit_note);
    }
    const std::size_t first_row = t.rows().size();
    std::vector<PlotPoint> contact_pressure, ratios;
    std::vector<double> shares;
    for (const RunPoint* p : a->sheared) {
      const Estimate r = p->bagnold("R"), pc = p->bagnold("pressure_contact");
      t.row();
      point_cells(t, *p);
      t.set("minus_r", negated(r))
          .set("Phi_tilde", p->bagnold("Phi"))
          .set("D_tilde", p->bagnold("dissipation"))
          .set("p_contact_tilde", pc);
      if (with_dashpot) {
        const Estimate dn = p->bagnold("dissipation_normal"), phi = p->bagnold("Phi");
        t.set("D_n_tilde", dn);
        if (dn.available() && phi.available() && phi.mean != 0.0) {
          const double share = dn.mean / phi.mean;
          t.set("dashpot_share",
                Estimate{share, std::hypot(dn.error, share * phi.error) / std::abs(phi.mean)});
          shares.push_back(share);
        }
      }
      if (a->dissipation && r.available()) {
        const auto& c = *a->dissipation;
        const double r2 = r.mean * r.mean;
        t.set("Phi_fit", Estimate{c.A + c.B * r2, combination_error(c.fit, {1.0, r2})});
      }
      if (r.available() && pc.available() && p->monodisperse) {
        // §10 in Bagnold units: Φ_K / (m γ̇³) = √(2d) μ (p_c / m γ̇²)(ω̂ / γ̇), ω̂/γ̇ = (1/8 + r²)^½.
        const double w = omega_hat(1.0, r.mean);
        const double phi_k = kanatani_dissipation(2, p->mu, pc.mean, w);
        const double c = std::sqrt(4.0) * p->mu;
        const double error = c * std::hypot(w * pc.error, pc.mean * r.mean / w * r.error);
        t.set("Phi_K_tilde", Estimate{phi_k, error});
        const Estimate phi = p->bagnold("Phi");
        if (phi.available() && phi.mean != 0.0) {
          const double ratio = phi_k / phi.mean;
          t.set("Phi_K_over_Phi",
                Estimate{ratio, std::hypot(error, ratio * phi.error) / std::abs(phi.mean)});
          ratios.push_back({-r.mean, ratio});
        }
        const Estimate friction = p->bagnold("dissipation");
        if (friction.available() && friction.mean != 0.0) {
          const double ratio = phi_k / friction.mean;
          t.set("Phi_K_over_D", Estimate{ratio, std::hypot(error, ratio * friction.error) /
                                                    std::abs(friction.mean)});
        }
        contact_pressure.push_back({-r.mean, pc.mean});
      }
      add_run_ids(t, *p);
    }
    if (!a->monodisperse)
      t.notes.push_back(series_text(*a) +
                        ": Phi_K not applicable: Kanatani's theory is for disks of one size");
    if (!ratios.empty()) {
      const auto [smallest, largest] =
          std::minmax_element(ratios.begin(), ratios.end(),
                              [](const PlotPoint& x, const PlotPoint& y) { return x.y < y.y; });
      t.notes.push_back(series_text(*a) + ": Phi_K / Phi from " + significant(smallest->y, 6) +
                        " (at -r = " + significant(smallest->x, 6) + ") to " +
                        significant(largest->y, 6) + " (at -r = " + significant(largest->x, 6) +
                        ")");
    }
    if (!shares.empty() && a->restitution < 1.0) {
      const auto [least, most] = std::minmax_element(shares.begin(), shares.end());
      t.notes.push_back(series_text(*a) + ": the dashpot takes " + significant(100.0 * *least, 3) +
                        " to " + significant(100.0 * *most, 3) +
                        " % of Phi~ (D_n~ / Phi~); Phi_K is compared with D~");
    }
    std::vector<std::size_t> rows;
    for (std::size_t r = first_row; r < t.rows().size(); ++r) rows.push_back(r);
    std::sort(contact_pressure.begin(), contact_pressure.end(),
              [](const PlotPoint& x, const PlotPoint& y) { return x.x < y.x; });
    const auto [lo, hi] = minus_r_range(*a);
    PlotPanel panel;
    panel.title = series_label(*a);
    panel.x.label = "−r = −R/" + std::string(kGammaDot);
    panel.y.label = "Φ̃ = Φ/(m" + std::string(kGammaDot) + "³)";
    panel.y.lowest = 0.0;  // every sink of the energy book dissipates: Φ, D, D_n ≥ 0
    const bool dashpot = with_dashpot && a->restitution < 1.0;
    panel.curves.push_back(
        {dashpot ? "Φ̃ = D̃ + D̃_n, simulation" : "simulation", CurveStyle::symbols, 1, 0, 1,
         table_points(t, rows, "minus_r", "Phi_tilde", "minus_r_err", "Phi_tilde_err")});
    if (dashpot) {  // the two sinks of the energy book, and which one Φ_K predicts
      panel.curves.push_back({"D̃, friction power (what Φ_K predicts)", CurveStyle::symbols, 3, 2, 1,
                              table_points(t, rows, "minus_r", "D_tilde", "", "D_tilde_err")});
      panel.curves.push_back({"D̃_n, normal dashpot", CurveStyle::symbols, 4, 6, 1,
                              table_points(t, rows, "minus_r", "D_n_tilde", "", "D_n_tilde_err")});
    }
    if (a->dissipation) {
      const auto& c = *a->dissipation;
      panel.curves.push_back({"fit A + B r²", CurveStyle::line, 1, 0, 1,
                              sampled([&](double x) { return c.A + c.B * x * x; }, lo, hi)});
    }
    // Φ_K as a line with p̃_c fitted as c0 + c1 r² over the series (points of several shear
    // rates at nearly the same r would make an interpolation zigzag).
    const auto [c0, c1] = least_squares_line(contact_pressure, [](double x) { return x * x; });
    panel.curves.push_back(
        {"Φ_K (Kanatani, sliding contacts; p̃_c fitted as c_0 + c_1 r^2)", CurveStyle::line, 2, 0, 2,
         sampled(
             [&](double x) {
               return kanatani_dissipation(2, a->mu, c0 + c1 * x * x, omega_hat(1.0, -x));
             },
             lo, hi)});
    panel.curves.push_back(
        {"", CurveStyle::symbols, 2, 4, 1,
         table_points(t, rows, "minus_r", "Phi_K_tilde", "", "Phi_K_tilde_err")});
    plot.panels.push_back(std::move(panel));
  }
  plot.footnotes.push_back(
      "Φ_K = 2μp̃_c(1/8 + r²)^{1/2}: every contact sliding at μf_n with the affine slip of the "
      "mean fields;");
  plot.footnotes.push_back(
      "the slip of velocity and spin fluctuations and of sticking contacts is left out: a "
      "prediction, not a fit (physics.md §10)");
  f.tables.push_back(std::move(t));
  f.plot = std::move(plot);
  return f;
}

}  // namespace spinshear::analysis
