#include "spinshear/analysis/effective_roughness.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "spinshear/analysis/fits.hpp"

namespace spinshear::analysis {

namespace {

// Which terms of C(β) a run contributes (§9).
struct RunTerms {
  bool sigma_plus = false;   // σ_+^sim finite and ≠ 0 (it normalises the term)
  bool sigma_minus = false;  // additionally R ≠ 0 and σ_−^sim finite and ≠ 0
};

struct Selection {
  std::vector<RunTerms> terms;
  std::size_t sigma_plus_terms = 0;
  std::size_t sigma_minus_terms = 0;
  std::string message;
};

void append(std::string& message, const std::string& text) {
  if (!message.empty()) message += "; ";
  message += text;
}

Selection select_terms(const std::vector<ShearRunStresses>& runs,
                       const EffectiveRoughnessOptions& options) {
  Selection s;
  s.terms.resize(runs.size());
  std::size_t skipped_sigma_plus = 0, zero_mismatch = 0, zero_sigma_minus = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const ShearRunStresses& run = runs[i];
    LunInputs probe = run.theory_inputs;
    probe.beta = 0.0;  // β is the unknown; check the measured inputs only
    try {
      validate(probe);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument("effective roughness: run " + std::to_string(i) + ": " +
                                  error.what());
    }
    if (!std::isfinite(run.gamma_dot) || !std::isfinite(run.mismatch)) {
      throw std::invalid_argument("effective roughness: run " + std::to_string(i) +
                                  " has a non-finite shear rate or mismatch R");
    }
    if (!std::isfinite(run.sigma_plus_measured) || run.sigma_plus_measured == 0.0) {
      ++skipped_sigma_plus;
      continue;
    }
    s.terms[i].sigma_plus = true;
    ++s.sigma_plus_terms;
    const double scaled_mismatch =
        run.gamma_dot != 0.0 ? std::abs(run.mismatch / run.gamma_dot) : std::abs(run.mismatch);
    if (run.mismatch == 0.0 || scaled_mismatch <= options.zero_mismatch_tolerance) {
      ++zero_mismatch;
    } else if (!std::isfinite(run.sigma_minus_measured) || run.sigma_minus_measured == 0.0) {
      ++zero_sigma_minus;
    } else {
      s.terms[i].sigma_minus = true;
      ++s.sigma_minus_terms;
    }
  }
  if (s.sigma_plus_terms == 0) {
    throw std::invalid_argument(
        "effective roughness: no usable run among " + std::to_string(runs.size()) +
        " (each needs a finite, non-zero measured sigma_plus to normalise C(beta))");
  }
  if (skipped_sigma_plus > 0) {
    append(s.message, std::to_string(skipped_sigma_plus) +
                          " run(s) left out: sigma_plus_measured zero or not finite");
  }
  if (zero_mismatch > 0)
    append(s.message,
           std::to_string(zero_mismatch) + " run(s) with R = 0 left out of the sigma_minus term");
  if (zero_sigma_minus > 0) {
    append(s.message, std::to_string(zero_sigma_minus) +
                          " run(s) with sigma_minus_measured zero or not finite left out of the "
                          "sigma_minus term");
  }
  return s;
}

// §9: C(β) over the selected terms.
double misfit(const std::vector<ShearRunStresses>& runs, const Selection& selection, double beta) {
  double c = 0.0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunTerms& terms = selection.terms[i];
    if (!terms.sigma_plus) continue;
    const ShearRunStresses& run = runs[i];
    LunInputs inputs = run.theory_inputs;
    inputs.beta = beta;
    const double plus_residual =
        (sigma_plus(inputs, run.gamma_dot) - run.sigma_plus_measured) / run.sigma_plus_measured;
    c += plus_residual * plus_residual;
    if (terms.sigma_minus) {
      const double minus_residual =
          (sigma_minus(inputs, run.mismatch) - run.sigma_minus_measured) / run.sigma_minus_measured;
      c += minus_residual * minus_residual;
    }
  }
  return c;
}

void validate_options(const EffectiveRoughnessOptions& options) {
  if (options.scan_points < 3)
    throw std::invalid_argument("effective roughness: scan_points must be >= 3");
  if (!(options.beta_tolerance > 0.0))
    throw std::invalid_argument("effective roughness: beta_tolerance must be > 0");
  if (!(options.curvature_step > 0.0 && options.curvature_step <= 0.5)) {
    throw std::invalid_argument("effective roughness: curvature_step must be in (0, 0.5]");
  }
  if (!(options.zero_mismatch_tolerance >= 0.0)) {
    throw std::invalid_argument("effective roughness: zero_mismatch_tolerance must be >= 0");
  }
}

// What the polish objective needs; exceptions are carried out of NLopt's C callback.
struct PolishState {
  const std::vector<ShearRunStresses>* runs;
  const Selection* selection;
  double best_beta;
  double best_misfit;
  std::exception_ptr error;
};

double polish_objective(const std::vector<double>& x, std::vector<double>& /*gradient*/,
                        void* data) {
  auto* state = static_cast<PolishState*>(data);
  try {
    const double c = misfit(*state->runs, *state->selection, x[0]);
    if (c < state->best_misfit) {
      state->best_misfit = c;
      state->best_beta = x[0];
    }
    return c;
  } catch (...) {
    state->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

}  // namespace

double roughness_misfit(const std::vector<ShearRunStresses>& runs, double beta,
                        const EffectiveRoughnessOptions& options) {
  validate_options(options);
  if (!(beta >= -1.0 && beta <= 1.0))
    throw std::invalid_argument("roughness_misfit: beta must be in [-1, 1]");
  const Selection selection = select_terms(runs, options);
  return misfit(runs, selection, beta);
}

EffectiveRoughness fit_effective_roughness(const std::vector<ShearRunStresses>& runs,
                                           const EffectiveRoughnessOptions& options) {
  validate_options(options);
  const Selection selection = select_terms(runs, options);
  EffectiveRoughness result;
  result.runs_used = selection.sigma_plus_terms;
  result.sigma_minus_terms = selection.sigma_minus_terms;
  result.message = selection.message;

  // 1. Bracketing scan: C is one-dimensional and cheap, so an even grid avoids local minima.
  const std::size_t m = options.scan_points;
  const double spacing = 2.0 / static_cast<double>(m - 1);
  auto grid = [&](std::size_t k) {
    return k + 1 == m ? 1.0 : -1.0 + spacing * static_cast<double>(k);
  };
  std::size_t best = 0;
  double best_misfit = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < m; ++k) {
    const double c = misfit(runs, selection, grid(k));
    if (c < best_misfit) {
      best_misfit = c;
      best = k;
    }
  }

  // 2. Local polish inside the bracket [β_{k−1}, β_{k+1}] with a bounded derivative-free method.
  const double lower = best == 0 ? -1.0 : grid(best - 1);
  const double upper = best + 1 == m ? 1.0 : grid(best + 1);
  PolishState state{&runs, &selection, grid(best), best_misfit, nullptr};
  nlopt::opt polish(nlopt::LN_BOBYQA, 1);
  polish.set_lower_bounds(std::vector<double>{lower});
  polish.set_upper_bounds(std::vector<double>{upper});
  polish.set_min_objective(polish_objective, &state);
  polish.set_xtol_abs(options.beta_tolerance);
  polish.set_maxeval(1000);
  polish.set_initial_step(0.25 * spacing);
  std::vector<double> x{grid(best)};
  double polished_misfit = 0.0;
  try {
    polish.optimize(x, polished_misfit);
  } catch (const nlopt::roundoff_limited&) {
    // The best point seen so far is kept in `state`; roundoff at C ≈ 0 is expected.
  } catch (const nlopt::forced_stop&) {
    if (state.error) std::rethrow_exception(state.error);
    throw;
  }
  if (state.error) std::rethrow_exception(state.error);
  result.beta_eff = state.best_beta;
  result.C_min = std::max(0.0, state.best_misfit);

  // 3. Curvature: least-squares parabola C ≈ c0 + c1 δ + α δ², δ = β − β_eff, through 5 samples
  //    spaced by h around β_eff (shifted inside [−1, 1] next to a bound).
  const double h = options.curvature_step;
  // (not std::clamp: for h > 1/4 its upper bound 1 − 4h falls below −1, which it does not allow)
  const double first = std::max(-1.0, std::min(result.beta_eff - 2.0 * h, 1.0 - 4.0 * h));
  std::vector<MeasuredPoint> samples;
  for (int k = 0; k < 5; ++k) {
    const double beta = std::min(1.0, first + h * k);
    samples.push_back({beta - result.beta_eff, misfit(runs, selection, beta), 1.0});
  }
  const LinearFit parabola = fit_linear_model(
      samples,
      {[](double) { return 1.0; }, [](double d) { return d; }, [](double d) { return d * d; }});
  result.alpha = parabola.coefficients[2];

  // 4. Δβ solves C(β_eff ± Δβ) = 2 C_min for the parabola: Δβ = sqrt(C_min/α).
  if (result.alpha <= 0.0) {
    result.delta_beta = std::numeric_limits<double>::infinity();
    append(result.message, "C(beta) is flat or concave at the minimum: delta_beta is infinite");
  } else if (selection.sigma_plus_terms + selection.sigma_minus_terms < 2) {
    // One term: C_min = 0 is reached wherever the theory crosses the one measurement, so the
    // misfit width compares nothing with nothing.
    result.delta_beta = std::numeric_limits<double>::quiet_NaN();
    append(result.message, "a single term in C(beta): the misfit width delta_beta is undefined");
  } else {
    result.delta_beta = result.C_min > 0.0 ? std::sqrt(result.C_min / result.alpha) : 0.0;
  }

  // 5. Status. A minimum on a bound comes first, whatever the number of terms or the curvature:
  //    there β_eff is where the range ends, not an estimate.
  const double boundary_distance = std::max(1e3 * options.beta_tolerance, 1e-9);
  if (result.beta_eff <= -1.0 + boundary_distance) {
    result.status = EffectiveRoughnessStatus::minimum_at_lower_bound;
    append(result.message,
           "minimum at beta = -1: the theory would need beta < -1; beta_eff is the bound, not an "
           "estimate");
  } else if (result.beta_eff >= 1.0 - boundary_distance) {
    result.status = EffectiveRoughnessStatus::minimum_at_upper_bound;
    append(result.message,
           "minimum at beta = +1: the theory would need beta > 1; beta_eff is the bound, not an "
           "estimate");
  } else if (result.alpha <= 0.0) {
    result.status = EffectiveRoughnessStatus::no_curvature;
  }
  return result;
}

double effective_roughness_uncertainty(const std::vector<ShearRunStresses>& runs,
                                       const std::vector<ShearRunErrors>& errors,
                                       std::size_t samples, std::uint64_t seed) {
  if (errors.size() != runs.size())
    throw std::invalid_argument("effective roughness uncertainty: one error entry per run");
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto draw = [&](double value, double error) {
    const double z = normal(generator);  // drawn even for an exact input: the stream stays aligned
    return std::isfinite(error) && error > 0.0 ? value + error * z : value;
  };
  EffectiveRoughnessOptions coarse;
  coarse.scan_points = 81;
  coarse.beta_tolerance = 1e-6;
  std::vector<double> refits;
  for (std::size_t k = 0; k < samples; ++k) {
    std::vector<ShearRunStresses> drawn = runs;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      ShearRunStresses& r = drawn[i];
      const ShearRunErrors& e = errors[i];
      r.theory_inputs.T_t = draw(r.theory_inputs.T_t, e.T_t);
      r.theory_inputs.T_r = std::max(0.0, draw(r.theory_inputs.T_r, e.T_r));
      r.theory_inputs.g0 = draw(r.theory_inputs.g0, e.g0);
      if (r.mismatch != 0.0) r.mismatch = draw(r.mismatch, e.mismatch);
      r.sigma_plus_measured = draw(r.sigma_plus_measured, e.sigma_plus);
      r.sigma_minus_measured = draw(r.sigma_minus_measured, e.sigma_minus);
    }
    try {
      refits.push_back(fit_effective_roughness(drawn, coarse).beta_eff);
    } catch (const std::invalid_argument&) {
      // a draw outside the physical range (T_t ≤ 0, g0 ≤ 0): not a refit
    }
  }
  if (refits.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  double mean = 0.0;
  for (double b : refits) mean += b;
  mean /= static_cast<double>(refits.size());
  double sum = 0.0;
  for (double b : refits) sum += (b - mean) * (b - mean);
  return std::sqrt(sum / static_cast<double>(refits.size() - 1));
}

}  // namespace spinshear::analysis
