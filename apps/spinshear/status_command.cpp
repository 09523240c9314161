// spinshear status: where every run of a campaign stands and why: done, running (its lock is
// held), failed with its message, interrupted at step S, never started; with the scheduler's
// view of each run's task when the campaign went to Slurm.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/campaign_status.hpp"
#include "spinshear/runner/run_one.hpp"
#include "spinshear/runner/slurm_backend.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::apps {

namespace {

struct StatusOptions {
  std::string target;
  std::string dir;
  bool json = false;
};

void run_status(const StatusOptions& o) {
  const runner::Target target = runner::resolve_target(o.target, o.dir);
  const runner::CampaignDir& dir = target.dir;
  std::optional<runner::Campaign> campaign;
  std::vector<std::string> notes;
  if (target.campaign_file) {
    try {
      campaign = runner::load_campaign(*target.campaign_file);
    } catch (const runner::CampaignError& e) {
      if (target.campaign_file == dir.campaign_copy()) {
        notes.push_back(dir.campaign_copy().string() +
                        " does not load any more; listing the run folders only");
      } else {
        for (const auto& d : e.diagnostics()) std::cerr << d.to_string() << "\n";
        std::cerr << "spinshear status: " << e.diagnostics().size() << " errors in "
                  << target.campaign_file->string() << "\n";
        throw CLI::RuntimeError(2);
      }
    }
  } else {
    if (!std::filesystem::is_directory(dir.runs()))
      throw runner::TargetError(dir.root().string() +
                                " is not a campaign folder (it has no runs/ folder; `spinshear run "
                                "CAMPAIGN.toml --dir " +
                                dir.root().string() + "` makes one)");
    notes.push_back("no campaign file known for " + dir.root().string() +
                    ": listing its run folders only (give the campaign file to see the runs "
                    "that never started)");
  }
  if (!std::filesystem::is_directory(dir.runs()) && campaign)
    notes.push_back(dir.root().string() + " does not exist yet: nothing has run (`spinshear run " +
                    target.campaign_file->string() + "` starts it)");

  const runner::CampaignStatus status =
      runner::campaign_status(dir, campaign ? &*campaign : nullptr);
  for (const auto& notice : status.notes) notes.push_back(notice);
  const auto& rows = status.rows;
  // The state parameters that vary in the campaign beyond ν, μ, γ̇, τ̃ and L (e, dt, ...).
  const auto& varying = status.varying;
  const runner::SchedulerView& scheduler = status.scheduler;
  const std::size_t done = status.done, running = status.running, failed = status.failed,
                    interrupted = status.interrupted, never = status.never_started,
                    drifting = status.not_stationary, others = status.not_in_campaign;
  const double percent = status.percent_done, wall = status.wall_seconds;
  const std::uint64_t merged = status.merged_runs;

  if (o.json) {
    nlohmann::json out;
    out["dir"] = dir.root().string();
    if (campaign) out["campaign"] = {{"name", campaign->name}, {"file", campaign->file}};
    out["runs"] = nlohmann::json::array();
    for (const auto& row : rows) {
      const auto& s = row.status;
      nlohmann::json j = {{"id", s.id},
                          {"state", runner::to_string(s.state)},
                          {"reason", s.reason()},
                          {"steps", s.steps},
                          {"total_steps", s.total_steps},
                          {"steps_live", s.live},
                          {"sessions", s.sessions},
                          {"wall_seconds", s.wall_seconds},
                          {"in_campaign", row.run != nullptr}};
      if (s.state == runner::RunState::failed) j["error"] = s.error;
      if (s.state == runner::RunState::complete)
        j["stationary"] = s.drift.empty();  // σ_+, p and T_t pass the drift test
      if (!s.drift.empty()) j["drift"] = s.drift;
      if (s.state == runner::RunState::running) j["holder"] = s.holder;
      if (s.state == runner::RunState::running && !s.target.empty()) j["target"] = s.target;
      if (row.run) {
        const auto& scene = row.run->spec.scene;
        j["strain"] = runner::strain_at(row, s.steps);
        j["nu"] = scene.nu;
        j["mu"] = scene.mu;
        j["gamma_dot"] = scene.gamma_dot;
        j["tau"] = scene.tau;
        const double scaled = row.run->spec.tau_scaled();
        j["tau_scaled"] = std::isfinite(scaled) ? nlohmann::json(scaled) : nlohmann::json(nullptr);
        j["box"] = scene.box;
        j["replica"] = row.run->spec.replica;
        for (const auto* p : varying) j[p->name] = runner::value_text(*p, row.run->spec);
      }
      if (row.task)
        j["scheduler"] = {
            {"job", row.task->job}, {"state", row.task->state}, {"reason", row.task->reason}};
      out["runs"].push_back(std::move(j));
    }
    out["summary"] = {{"runs", rows.size()},        {"done", done},
                      {"running", running},         {"failed", failed},
                      {"interrupted", interrupted}, {"never_started", never},
                      {"percent_done", percent},    {"wall_seconds", wall},
                      {"merged_runs", merged},      {"not_stationary", drifting}};
    if (scheduler.any_submission)
      out["scheduler"] = {{"merge_jobs", scheduler.merge_jobs}, {"problems", scheduler.problems}};
    out["notes"] = notes;
    std::cout << out.dump(2) << "\n";
    return;
  }

  if (campaign)
    std::cout << "campaign " << campaign->name << " (" << campaign->file << ") in "
              << dir.root().string() << "\n";
  else
    std::cout << "campaign folder " << dir.root().string() << "\n";
  for (const auto& note : notes) std::cout << "note: " << note << "\n";
  const bool with_scheduler = scheduler.any_submission;
  // L when the campaign's runs differ in it (a box chosen per density): rows of one (ν, μ, γ̇,
  // τ̃) are then told apart.
  const bool box_varies =
      campaign && std::any_of(campaign->runs.begin(), campaign->runs.end(), [&](const auto& run) {
        return run.spec.scene.box != campaign->runs.front().spec.scene.box;
      });
  std::string extra = box_varies ? fmt::format("{:<7} ", "L") : std::string();
  for (const auto* p : varying) extra += fmt::format("{:<11} ", p->name);
  std::cout << fmt::format(
      "\n{:<16}  {:<7}  {:<19} {:>5}  {:<11}  {:>8}  {:>4}  {:<6} {:<5} {:<9} {:<8}  {}{}{}\n",
      "id", "state", "steps", "done", "strain", "wall", "sess", "nu", "mu", "gamma_dot", "tau/gd^2",
      extra, with_scheduler ? "scheduler             " : "", "why");
  for (const auto& row : rows) {
    const auto& s = row.status;
    const std::string steps = std::to_string(s.steps) + "/" + std::to_string(s.total_steps);
    const double fraction = s.total_steps > 0 ? 100.0 * static_cast<double>(s.steps) /
                                                    static_cast<double>(s.total_steps)
                                              : 0.0;
    std::string strain = "-", nu = "-", mu = "-", gamma_dot = "-", tau = "-";
    if (row.run) {
      const auto& scene = row.run->spec.scene;
      strain = schema::significant(runner::strain_at(row, s.steps), 3) + "/" +
               schema::significant(runner::strain_at(row, s.total_steps), 3);
      nu = schema::significant(scene.nu, 3);
      mu = schema::significant(scene.mu, 3);
      gamma_dot = schema::significant(scene.gamma_dot, 3);
      // The torque as the campaigns give it: tau~/gamma_dot^2, or tau~ itself when gamma_dot = 0.
      const double scaled = row.run->spec.tau_scaled();
      tau = std::isfinite(scaled) ? schema::significant(scaled, 3)
                                  : "tau=" + schema::significant(scene.tau, 3);
    }
    std::string task;
    if (with_scheduler) {
      task = row.task ? row.task->job + " " + row.task->state +
                            (row.task->reason.empty() ? "" : " (" + row.task->reason + ")")
                      : std::string("-");
      task.resize(std::max<std::size_t>(task.size(), 22), ' ');
      task += ' ';
    }
    const std::string wall_text = s.wall_seconds > 0 ? schema::duration_text(s.wall_seconds) : "-";
    std::cout << fmt::format(
        "{:<16}  {:<7}  {:<19} {:>4.0f}%  {:<11}  {:>8}  {:>4}  {:<6} {:<5} {:<9} {:<8}  ", s.id,
        runner::to_string(s.state), steps, fraction, strain, wall_text, s.sessions, nu, mu,
        gamma_dot, tau);
    if (box_varies)
      std::cout << fmt::format("{:<7} ",
                               row.run ? schema::significant(row.run->spec.scene.box, 4) : "-");
    for (const auto* p : varying)
      std::cout << fmt::format("{:<11} ", row.run ? runner::value_text(*p, row.run->spec) : "-");
    std::cout << task << s.reason() << (row.run || !campaign ? "" : " (not in this campaign)")
              << "\n";
  }
  std::cout << "\n"
            << rows.size() << (rows.size() == 1 ? " run: " : " runs: ") << done << " done, "
            << running << " running, " << failed << " failed, " << interrupted + never
            << " pending (" << interrupted << " interrupted, " << never << " never started); "
            << schema::significant(percent, 3) << "% of the particle-steps done; "
            << schema::duration_text(wall) << " of wall clock in the stores";
  if (others > 0 && campaign) std::cout << "; " << others << " of them not in the campaign";
  std::cout << "\n";
  if (drifting > 0)
    std::cout << "warning: " << drifting << " complete run" << (drifting == 1 ? "" : "s")
              << " with a window that is not stationary (sigma_plus, pressure or T_t drift "
                 "beyond 3 standard errors between its first and last thirds, physics.md §13): "
                 "a longer warm-up (warmup_strain = \"auto\"), a longer window or a larger box\n";
  std::cout << "merged: " << dir.campaign_db().string() << " holds " << merged << " complete "
            << (merged == 1 ? "run" : "runs")
            << (std::filesystem::exists(dir.campaign_db())
                    ? ""
                    : " (not written yet: `spinshear merge`)")
            << "\n";
  if (with_scheduler) {
    for (const auto& job : scheduler.merge_jobs) std::cout << "slurm merge job " << job << "\n";
    for (const auto& problem : scheduler.problems) std::cout << "slurm: " << problem << "\n";
  }
}

}  // namespace

void add_status_command(CLI::App& app) {
  auto options = std::make_shared<StatusOptions>();
  CLI::App* cmd = app.add_subcommand(
      "status",
      "Every run's state (done, running, failed with its message, interrupted at step S, never "
      "started), its progress and wall time, the scheduler's view on Slurm, and a summary");
  add_campaign_target(*cmd, options->target, options->dir);
  cmd->add_flag("--json", options->json, "print the status as one JSON object");
  cmd->callback([options]() { run_status(*options); });
}

}  // namespace spinshear::apps
