// spinshear fit: the constitutive coefficients of every (ν, μ) series of one or more stores
// (physics.md §8–10): β̄, β_eff ± Δβ, Φ̃ = A + B r², the direct fits A_+, B_+, A_− and Kanatani's
// A, B/3, B/3 beside them. A readable table, or with --json one JSON object.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "option_checks.hpp"
#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"
#include "store_arguments.hpp"
#include "usage_error.hpp"

namespace spinshear::apps {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct FitOptions {
  std::vector<std::string> stores;
  bool json = false;
  std::size_t theta_bins = 30;
  double nu_tolerance = 0.005;
  std::vector<double> nu, mu;
  std::string runs_where;
  std::string g0 = "peak";
};

std::string status_name(analysis::EffectiveRoughnessStatus s) {
  switch (s) {
    case analysis::EffectiveRoughnessStatus::interior_minimum:
      return "interior";
    case analysis::EffectiveRoughnessStatus::minimum_at_lower_bound:
      return "lower_bound";
    case analysis::EffectiveRoughnessStatus::minimum_at_upper_bound:
      return "upper_bound";
    case analysis::EffectiveRoughnessStatus::no_curvature:
      return "no_curvature";
  }
  return "unknown";
}

// NaN and infinities become null.
json number(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json series_json(const analysis::SeriesAnalysis& a) {
  json j;
  j["name"] = analysis::series_name(a, false);
  // Every state parameter of the series by its runs column (box, dt, restitution, ...).
  for (const auto& [column, value] : a.state) {
    if (const auto* x = std::get_if<double>(&value))
      j[column] = number(*x);
    else if (const auto* n = std::get_if<std::uint64_t>(&value))
      j[column] = *n;
    else if (const auto* t = std::get_if<std::string>(&value))
      j[column] = *t;
  }
  j["nu_requested"] = a.nu_requested;
  j["nu"] = number(a.nu);
  j["mu"] = a.mu;
  j["named"] = a.named;
  j["points"] = a.points.size();
  j["sheared_points"] = a.sheared.size();
  j["run_ids"] = a.run_ids();
  j["r_min"] = number(a.r_min());
  j["r_max"] = number(a.r_max());
  if (a.angles) {
    j["beta_bar"] = {{"value", number(a.angles->mean_roughness)},
                     {"error", number(a.angles->mean_roughness_error)},
                     {"error_independent", number(a.angles->mean_roughness_error_independent)},
                     {"error_method", a.angles->error_method},
                     {"weighted", number(a.angles->weighted_roughness)},
                     {"weighted_error", number(a.angles->weighted_roughness_error)},
                     {"collisions", a.angles->collisions},
                     {"roughness_samples", a.angles->roughness_samples}};
  } else {
    j["beta_bar"] = nullptr;
  }
  if (a.roughness) {
    const auto& e = *a.roughness;
    j["beta_eff"] = {{"value", e.beta_eff},
                     {"error", number(e.beta_eff_error)},
                     {"misfit_width", number(e.delta_beta)},
                     {"delta_beta", number(e.delta_beta)},
                     {"C_min", e.C_min},
                     {"alpha", e.alpha},
                     {"status", status_name(e.status)},
                     {"at_bound", e.at_bound()},
                     {"sigma_plus_terms", e.runs_used},
                     {"sigma_minus_terms", e.sigma_minus_terms},
                     {"message", e.message}};
  } else {
    j["beta_eff"] = nullptr;
    j["beta_eff_note"] = a.roughness_note;
  }
  auto square_fit = [](const analysis::ConstantPlusSquareFit& f, const char* a_name,
                       const char* b_name) {
    return json{{a_name, f.A},
                {std::string(a_name) + "_error", number(f.A_error)},
                {b_name, f.B},
                {std::string(b_name) + "_error", number(f.B_error)},
                {"chi2_dof", number(f.fit.reduced_chi_squared())},
                {"points", f.fit.degrees_of_freedom + 2}};
  };
  j["dissipation"] = a.dissipation ? square_fit(*a.dissipation, "A", "B") : json(nullptr);
  j["sigma_plus"] = a.sigma_plus ? square_fit(*a.sigma_plus, "A_plus", "B_plus") : json(nullptr);
  j["sigma_minus"] = a.sigma_minus
                         ? json{{"A_minus", a.sigma_minus->slope},
                                {"A_minus_error", number(a.sigma_minus->slope_error)},
                                {"chi2_dof", number(a.sigma_minus->fit.reduced_chi_squared())}}
                         : json(nullptr);
  j["kanatani"] = a.kanatani ? json{{"A_plus", a.kanatani->A_plus},
                                    {"A_plus_error", number(a.kanatani->A_plus_error)},
                                    {"B_plus", a.kanatani->B_plus},
                                    {"B_plus_error", number(a.kanatani->B_plus_error)},
                                    {"A_minus", a.kanatani->A_minus},
                                    {"A_minus_error", number(a.kanatani->A_minus_error)}}
                             : json(nullptr);
  j["fit_note"] = a.fit_note;
  return j;
}

std::string pm(double value, double error) {
  if (!std::isfinite(value)) return "-";
  if (std::isfinite(error)) return fmt::format("{:.4g} ± {:.2g}", value, error);
  return fmt::format("{:.4g}", value);
}

std::string padded(const std::string& text, std::size_t width) {
  // Width in characters, counting '±' (two bytes in UTF-8) as one.
  std::size_t shown = 0;
  for (unsigned char c : text) shown += (c & 0xC0) != 0x80;
  return text + std::string(shown < width ? width - shown : 1, ' ');
}

void print_series(std::ostream& out, const analysis::SeriesAnalysis& a) {
  out << fmt::format("{}  ({} point(s), {} sheared, {} run(s)", analysis::series_name(a, false),
                     a.points.size(), a.sheared.size(), a.run_ids().size());
  if (std::isfinite(a.r_min()))
    out << fmt::format(", r from {:.3g} to {:.3g}", a.r_min(), a.r_max());
  out << ")\n";
  if (a.angles)
    out << "  beta_bar     "
        << padded(pm(a.angles->mean_roughness, a.angles->mean_roughness_error), 22) << "from "
        << a.angles->roughness_samples << " of " << a.angles->collisions << " collisions ("
        << a.angles->error_method << ")\n"
        << "  beta_bar_w   "
        << padded(pm(a.angles->weighted_roughness, a.angles->weighted_roughness_error), 22)
        << "xi_t^2-weighted: -sum(xi_t' xi_t) / sum(xi_t^2), robust to xi_t -> 0\n";
  else
    out << "  beta_bar     -                     (no collisions recorded)\n";
  if (a.roughness) {
    const auto& e = *a.roughness;
    out << "  beta_eff     " << padded(pm(e.beta_eff, e.beta_eff_error), 22)
        << fmt::format("C_min = {:.3g}, {} sigma_+ and {} sigma_- terms, {}", e.C_min, e.runs_used,
                       e.sigma_minus_terms, status_name(e.status))
        << "\n";
    out << "               misfit width delta_beta = sqrt(C_min/alpha) = "
        << (std::isfinite(e.delta_beta) ? fmt::format("{:.3g}", e.delta_beta)
            : std::isinf(e.delta_beta)  ? "infinite (C flat or concave)"
                                        : "undefined (a single term)")
        << "\n";
    if (!e.message.empty()) out << "               (" << e.message << ")\n";
  } else {
    out << "  beta_eff     -                     (" << a.roughness_note << ")\n";
  }
  if (a.dissipation) {
    const double chi2 =
        a.dissipation->fit.reduced_chi_squared();  // NaN without a degree of freedom
    const std::string chi2_text =
        std::isfinite(chi2) ? fmt::format("{:.3g}", chi2) : "- (no degree of freedom)";
    out << "  Phi~ = A + B r^2:  A = " << pm(a.dissipation->A, a.dissipation->A_error)
        << ",  B = " << pm(a.dissipation->B, a.dissipation->B_error) << "  (chi2/dof " << chi2_text
        << ")\n";
  }
  out << "               " << padded("direct fit", 22) << "Kanatani (from Phi~)\n";
  auto row = [&](const char* name, double v, double e, double kv, double ke, const char* k_name) {
    out << "  " << padded(name, 13) << padded(pm(v, e), 22) << pm(kv, ke);
    if (std::isfinite(kv)) out << "   (" << k_name << ")";
    out << "\n";
  };
  const double nan = std::nan("");
  row("A_+", a.sigma_plus ? a.sigma_plus->A : nan, a.sigma_plus ? a.sigma_plus->A_error : nan,
      a.kanatani ? a.kanatani->A_plus : nan, a.kanatani ? a.kanatani->A_plus_error : nan, "A");
  row("B_+", a.sigma_plus ? a.sigma_plus->B : nan, a.sigma_plus ? a.sigma_plus->B_error : nan,
      a.kanatani ? a.kanatani->B_plus : nan, a.kanatani ? a.kanatani->B_plus_error : nan, "B/3");
  row("A_-", a.sigma_minus ? a.sigma_minus->slope : nan,
      a.sigma_minus ? a.sigma_minus->slope_error : nan, a.kanatani ? a.kanatani->A_minus : nan,
      a.kanatani ? a.kanatani->A_minus_error : nan, "B/3");
  if (!a.fit_note.empty()) out << "  note: " << a.fit_note << "\n";
}

void run_fit(const FitOptions& o) {
  analysis::LoadOptions load;
  load.theta_bins = o.theta_bins;
  load.runs_where = o.runs_where;
  load.g0 = analysis::parse_contact_estimator(o.g0);
  const std::vector<fs::path> files = store_files(o.stores);
  const analysis::Campaign campaign = analysis::load_campaign(files, load);
  for (const auto& notice : campaign.notices)
    std::cerr << "spinshear fit: note: " << notice << "\n";
  if (campaign.runs.empty() && !o.runs_where.empty())
    throw UsageError("--runs \"" + o.runs_where +
                     "\": no complete run of the store(s) satisfies it: nothing to fit");
  for (const auto& warning : analysis::stationarity_warnings(campaign.runs))
    std::cerr << "spinshear fit: warning: " << warning << "\n";
  if (campaign.runs.empty())
    throw std::runtime_error(
        "no complete run in the store(s) given: nothing to fit (run or finish "
        "the campaign first)");
  analysis::FigureOptions options;
  options.match.nu_tolerance = o.nu_tolerance;
  options.nu = o.nu;
  options.mu = o.mu;
  const analysis::Study study = analysis::make_study(campaign, options);
  for (const auto& notice : study.notices) std::cerr << "spinshear fit: note: " << notice << "\n";
  if (study.points.empty())
    throw UsageError(
        "no run inside the chosen --nu / --mu: nothing to fit (the notes above name "
        "the runs left out)");
  if (o.json) {
    json j;
    std::vector<std::string> sources;
    for (const auto& given : o.stores) sources.push_back(given);  // a folder as itself
    j["sources"] = sources;
    j["runs"] = campaign.runs.size();
    j["series"] = json::array();
    for (const auto& a : study.analyses) j["series"].push_back(series_json(a));
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "spinshear fit: " << campaign.runs.size() << " complete run(s) in "
            << campaign.files.size() << " file(s), " << study.analyses.size()
            << " series; values ± one standard error, stresses in m gamma_dot^2\n";
  for (const auto& a : study.analyses) {
    std::cout << "\n";
    print_series(std::cout, a);
  }
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto o = std::make_shared<FitOptions>();
  CLI::App* cmd = app.add_subcommand(
      "fit",
      "Constitutive coefficients per (nu, mu) from run stores or campaign databases: beta_bar, "
      "beta_eff +- delta_beta, Phi~ = A + B r^2, direct fits A_+, B_+, A_- and Kanatani's A, B/3, "
      "B/3");
  cmd->add_option("DB", o->stores,
                  "run store(s), merged campaign database(s) (SQLite) or campaign folder(s), "
                  "whose run stores are read as they are")
      ->required()
      ->check(store_or_folder);
  cmd->add_flag("--json", o->json, "print one JSON object instead of the table");
  cmd->add_option("--theta-bins", o->theta_bins, "impact-angle bins over [0, pi/2] for beta_bar")
      ->capture_default_str()
      ->check(count_range(1, 3600));
  cmd->add_option("--nu-tolerance", o->nu_tolerance,
                  "runs belong to one series when their nu_requested differ by at most this")
      ->capture_default_str()
      ->check(finite_range(0.0, 0.1));
  cmd->add_option("--nu", o->nu, "only the series of these requested nu; default all")
      ->delimiter(',')
      ->check(finite_range(0.0, 1.0));
  cmd->add_option("--mu", o->mu, "only the series of these mu; default all")
      ->delimiter(',')
      ->check(finite_range(0.0, 1e6));
  cmd->add_option("--runs", o->runs_where,
                  "only the runs that satisfy this SQL condition on the runs table")
      ->check(non_empty);
  cmd->add_option("--g0", o->g0,
                  "the contact value of Lun's theory: peak (its window follows the contact peak) "
                  "or fit (the fixed window g0_fit_width, as spinshear before schema version 7)")
      ->capture_default_str()
      ->check(CLI::IsMember({"peak", "fit"}));
  cmd->callback([o]() { run_fit(*o); });
}

}  // namespace spinshear::apps
