#include "plan_tolerance_output.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <ostream>
#include <sstream>

#include "spinshear/planning/accuracy_model.hpp"
#include "spinshear/planning/tolerance_plan.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/output_file.hpp"

namespace spinshear::apps {

using planning::AccuracyModel;
using planning::standard_errors;
using planning::ToleranceProposal;
using schema::fixed;
using schema::significant;

double parse_tolerance(const std::string& text) {
  std::string t = text;
  bool percent = !t.empty() && t.back() == '%';
  if (percent) t.pop_back();
  double v = 0;
  std::size_t used = 0;
  try {
    v = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != t.size())
    throw CLI::ValidationError("--tolerance", "'" + text + "' is not a number (e.g. 5% or 0.05)");
  if (percent) v /= 100.0;
  if (!(v > 0.0 && v < 1.0))
    throw CLI::ValidationError("--tolerance", "'" + text + "' must lie between 0 and 100 %");
  return v;
}

void plan_to_tolerance(std::ostream& out, const runner::Campaign& campaign,
                       const ToleranceOptions& options) {
  AccuracyModel model;
  try {
    model = planning::read_accuracy_model(options.model);
  } catch (const std::runtime_error& e) {
    throw CLI::ValidationError("--model", e.what());
  }
  const std::vector<ToleranceProposal> proposals =
      planning::propose(campaign, model, options.tolerance, options.confidence);
  out << "campaign " << campaign.name << " (" << campaign.file << ") to a tolerance of "
      << significant(100 * options.tolerance, 3) << " % on sigma~+-, p~, Phi~, T~, g0 ("
      << significant(200 * options.tolerance, 3) << " % on beta_eff), by the accuracy model "
      << options.model.string() << ", its statistical error at "
      << standard_errors(options.confidence) << ":\n";
  if (!options.summary) {
    out << fmt::format(
        "\n{:<16} {:>5} {:>4} {:>7} {:>4} | {:>6} {:>5} {:>5} {:>6} {:>8} {:>5} | {:>6} {:>5} "
        "{:>5} {:>6} {:>8} {:>5} {}\n",
        "grid", "nu", "mu", "tau/gd2", "reps", "dt", "L", "warm", "window", "CPU s", "err", "dt",
        "L", "warm", "window", "CPU s", "err", "worst / note");
    out << std::string(16 + 6 + 5 + 8 + 5, ' ') << "| the file's settings" << std::string(18, ' ')
        << "| proposed\n";
  }
  double file_total = 0, total = 0, file_ps = 0, ps = 0;
  std::size_t changed = 0;
  for (const ToleranceProposal& p : proposals) {
    file_total += p.file_seconds;
    total += p.seconds;
    file_ps += p.file_particle_steps;
    ps += p.particle_steps;
    const engine::Scene& scene = p.run->spec.scene;
    const double to_window = p.sheared ? scene.dt * scene.gamma_dot : scene.dt;
    const auto& protocol = p.run->spec.protocol;
    // A window that differs by less than a step is the same (windows are whole steps).
    if (p.covered &&
        (p.dt != scene.dt || p.box != scene.box ||
         std::abs(p.window - static_cast<double>(protocol.measure_steps) * to_window) > to_window))
      ++changed;
    if (options.summary) continue;
    const double ts = p.run->spec.tau_scaled();
    auto err = [](double w) { return std::isfinite(w) ? fixed(100 * w, 0) + "%" : "-"; };
    out << fmt::format(
        "{:<16.16} {:>5.3g} {:>4.2g} {:>7} {:>4} | {:>6.4g} {:>5.4g} {:>5.3g} {:>6.3g} {:>8.3g} "
        "{:>5} | {:>6.4g} {:>5.4g} {:>5.3g} {:>6.3g} {:>8.3g} {:>5} {}\n",
        p.run->grid, scene.nu, scene.mu, std::isfinite(ts) ? significant(ts, 3) : "-", p.replicas,
        scene.dt, scene.box, static_cast<double>(protocol.warmup_steps) * to_window,
        static_cast<double>(protocol.measure_steps) * to_window, p.file_seconds,
        err(p.file_worst_error), p.dt, p.box, p.warmup, p.window, p.seconds, err(p.worst_error),
        p.note.empty() ? p.worst_quantity : p.note);
  }
  out << "\n(err: the largest predicted error / its tolerance over the quantities and the model "
         "states of the point;\n windows in strain, in time when gamma_dot = 0; CPU s of all "
         "replicas at the model's measured CPU s per particle-step)\n";
  out << fmt::format(
      "\n{} grid points, {} changed. The file's settings: {:.3g} particle-steps, {:.3g} CPU h "
      "({:.3g} h on 2 cores).\nProposed: {:.3g} particle-steps, {:.3g} CPU h ({:.3g} h on 2 "
      "cores): {}.\n",
      proposals.size(), changed, file_ps, file_total / 3600, file_total / 7200, ps, total / 3600,
      total / 7200,
      // A factor of at least 1, said the way it goes: 1.9× more expensive, not 0.52× cheaper.
      !(total > 0 && file_total > 0) ? std::string("no cost to compare")
      : total > file_total
          ? fmt::format("{:.2g}× more expensive than the file's", total / file_total)
          : fmt::format("{:.2g}× less expensive than the file's", file_total / total));
  // Per grid point, where the model is extrapolated and by how much (stderr, like every warning).
  std::size_t beyond = 0;
  for (const ToleranceProposal& p : proposals) {
    if (p.warnings.empty()) continue;
    ++beyond;
    const engine::Scene& scene = p.run->spec.scene;
    const double ts = p.run->spec.tau_scaled();
    std::string text;
    for (const std::string& w : p.warnings) text += (text.empty() ? "" : "; ") + w;
    std::cerr << "spinshear plan: warning: " << p.run->grid << " (nu = " << significant(scene.nu, 6)
              << ", mu = " << significant(scene.mu, 6)
              << (scene.restitution == 1.0 ? "" : ", e = " + significant(scene.restitution, 6))
              << ", tau/gd2 = " << (std::isfinite(ts) ? significant(ts, 4) : "-") << "): judged by "
              << p.states << ": " << text << "; the model's laws are extrapolated there\n";
  }
  if (beyond > 0)
    out << beyond << " grid point(s) lie beyond the model's measured states: warnings on stderr "
        << "say where and by how much.\n";
  if (!options.write.empty()) {
    std::ifstream original_file(campaign.file);
    if (!original_file) throw std::runtime_error("cannot read " + campaign.file);
    std::stringstream original;
    original << original_file.rdbuf();
    const std::string text = planning::adjusted_campaign_text(
        original.str(), proposals, options.write.stem().string(), options.tolerance,
        options.confidence, options.model.filename().string());
    // Read back before it is written: the file must be a campaign the reader accepts.
    runner::parse_campaign(text, options.write.string());
    schema::write_output_file(options.write, "--write", text, {campaign.file, options.model});
    out << "wrote " << options.write.string() << "\n";
  }
}

}  // namespace spinshear::apps
