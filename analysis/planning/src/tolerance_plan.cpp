#include "spinshear/planning/tolerance_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "spinshear/engine/protocol.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::planning {

using schema::significant;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The model states a grid point is judged by: those with its torque (or without) and its
// restitution (any e when none has it), at the measured ν nearest to its own (both when two are
// equally near: the conservative choice), each at the measured μ nearest to its own (again both
// on a tie). The proposal must satisfy every one of them. `extrapolated`: the point lies outside
// the measured densities.
std::vector<const ModelState*> states_for(const AccuracyModel& model, double nu, double mu,
                                          double restitution, bool torque, bool* extrapolated) {
  std::vector<const ModelState*> pool;
  for (const ModelState& s : model.states)
    if (s.torque == torque && s.restitution == restitution) pool.push_back(&s);
  if (pool.empty())
    for (const ModelState& s : model.states)
      if (s.torque == torque) pool.push_back(&s);
  if (pool.empty())
    for (const ModelState& s : model.states) pool.push_back(&s);
  double lowest = 2.0, highest = -1.0, nearest = 1e300;
  for (const ModelState* s : pool) {
    lowest = std::min(lowest, s->nu);
    highest = std::max(highest, s->nu);
    nearest = std::min(nearest, std::abs(s->nu - nu));
  }
  *extrapolated = nu < lowest - 1e-9 || nu > highest + 1e-9;
  std::set<double> densities;
  for (const ModelState* s : pool)
    if (std::abs(s->nu - nu) <= nearest + 1e-9) densities.insert(s->nu);
  std::vector<const ModelState*> chosen;
  for (double density : densities) {
    double best = 1e300;
    for (const ModelState* s : pool)
      if (std::abs(s->nu - density) < 1e-9) best = std::min(best, std::abs(s->mu - mu));
    for (const ModelState* s : pool)
      if (std::abs(s->nu - density) < 1e-9 && std::abs(std::abs(s->mu - mu) - best) < 1e-9)
        chosen.push_back(s);
  }
  return chosen;
}

// Where the point (ν, μ, e) lies beyond the states it is judged by, and by how much: e differs
// from theirs; μ is outside the μ measured at their density; ν is outside the measured
// densities of the model.
std::vector<std::string> extrapolations(const AccuracyModel& model,
                                        const std::vector<const ModelState*>& states, double nu,
                                        double mu, double restitution) {
  std::vector<std::string> out;
  std::set<double> other_e;
  for (const ModelState* s : states)
    if (s->restitution != restitution) other_e.insert(s->restitution);
  for (double e : other_e)
    out.push_back(fmt::format("e = {} judged by states measured at e = {} ({} away)",
                              significant(restitution, 6), significant(e, 6),
                              significant(std::abs(e - restitution), 3)));
  std::set<double> densities;
  for (const ModelState* s : states) densities.insert(s->nu);
  for (double density : densities) {
    double lo = 1e300, hi = -1e300;
    for (const ModelState& s : model.states)
      if (std::abs(s.nu - density) < 1e-9) lo = std::min(lo, s.mu), hi = std::max(hi, s.mu);
    if (mu < lo - 1e-9 || mu > hi + 1e-9) {
      const std::string measured =
          lo == hi ? "mu = " + significant(lo, 6)
                   : "mu in [" + significant(lo, 6) + ", " + significant(hi, 6) + "]";
      out.push_back(fmt::format("mu = {} beyond the {} measured at nu = {} ({} away)",
                                significant(mu, 6), measured, significant(density, 6),
                                significant(mu < lo ? lo - mu : mu - hi, 3)));
    }
  }
  double lowest = 2.0, highest = -1.0;
  for (const ModelState& s : model.states) {
    lowest = std::min(lowest, s.nu);
    highest = std::max(highest, s.nu);
  }
  if (nu < lowest - 1e-9 || nu > highest + 1e-9)
    out.push_back(fmt::format("nu = {} outside the measured nu in [{}, {}] ({} {})",
                              significant(nu, 6), significant(lowest, 6), significant(highest, 6),
                              significant(nu < lowest ? lowest - nu : nu - highest, 3),
                              nu < lowest ? "below" : "above"));
  return out;
}

// The window rounded up to two significant digits: campaign files stay readable.
double round_up(double w) {
  if (!(w > 0)) return w;
  const double scale = std::pow(10.0, std::floor(std::log10(w)) - 1.0);
  return std::ceil(w / scale - 1e-9) * scale;
}

struct Setting {
  double dt, box, warmup, window;
};

// N × steps of one replica of `run` with `s` (windows as strain when sheared, as time when not).
double particle_steps(const runner::PlannedRun& run, const Setting& s, bool sheared) {
  engine::Scene scene = run.spec.scene;
  scene.dt = s.dt;
  scene.box = s.box;
  const std::uint64_t warm = sheared ? engine::steps_for(s.warmup, -1.0, scene, "warmup")
                                     : engine::steps_for(-1.0, s.warmup, scene, "warmup");
  const std::uint64_t measure = sheared ? engine::steps_for(s.window, -1.0, scene, "measure")
                                        : engine::steps_for(-1.0, s.window, scene, "measure");
  return static_cast<double>(scene.particle_count()) * static_cast<double>(warm + measure);
}

// The runs whose statistics average into a quantity of one grid point: its replicas; for
// β_eff, fitted to a whole (ν, μ) series (physics.md §9), the replicas of all the series' sheared
// points.
struct Averaged {
  double replicas = 1, series = 1;
  double of(Quantity q) const { return q == Quantity::beta_eff ? replicas * series : replicas; }
};

// The largest e_q / tol_q over the quantities and states (NaN when none is compared), and which.
double worst(const std::vector<const ModelState*>& states, const std::vector<Quantity>& quantities,
             const Setting& s, const Averaged& runs, double tolerance, double confidence,
             std::string* which) {
  double w = kNaN;
  for (const ModelState* state : states)
    for (Quantity q : quantities) {
      const double e = predicted_error(*state, q, s.dt, s.box, s.window, runs.of(q), confidence);
      if (!std::isfinite(e)) continue;
      const double ratio = e / tolerance_of(q, tolerance);
      if (!(ratio <= w)) {
        w = ratio;
        if (which) *which = name(q);
      }
    }
  return w;
}

}  // namespace

std::string standard_errors(double confidence) {
  return significant(confidence, 3) + (confidence == 1.0 ? " standard error" : " standard errors");
}

std::vector<ToleranceProposal> propose(const runner::Campaign& campaign, const AccuracyModel& model,
                                       double tolerance, double confidence) {
  // Grid points: the runs but for their replica (listed together, replica 0 first).
  std::vector<ToleranceProposal> proposals;
  std::map<std::string, std::size_t> index;
  for (const runner::PlannedRun& run : campaign.runs) {
    schema::RunSpec point = run.spec;
    point.replica = 0;
    point.scene.seed = 0;
    const std::string key = run.grid + "|" + point.canonical();
    auto it = index.find(key);
    if (it != index.end()) {
      ++proposals[it->second].replicas;
      continue;
    }
    index.emplace(key, proposals.size());
    ToleranceProposal p;
    p.run = &run;
    proposals.push_back(p);
  }

  // The sheared grid points of every (ν, μ): the series β_eff is fitted to.
  std::map<std::pair<double, double>, std::size_t> series_points;
  for (const ToleranceProposal& p : proposals)
    if (p.run->spec.scene.gamma_dot > 0.0)
      ++series_points[{p.run->spec.scene.nu, p.run->spec.scene.mu}];

  for (ToleranceProposal& p : proposals) {
    const runner::PlannedRun& run = *p.run;
    const engine::Scene& scene = run.spec.scene;
    const auto& protocol = run.spec.protocol;
    p.sheared = scene.gamma_dot > 0.0;
    const double to_window = p.sheared ? scene.dt * scene.gamma_dot : scene.dt;
    const Setting file{scene.dt, scene.box, static_cast<double>(protocol.warmup_steps) * to_window,
                       static_cast<double>(protocol.measure_steps) * to_window};
    const double R = static_cast<double>(p.replicas);
    const Averaged runs{
        R, static_cast<double>(std::max<std::size_t>(1, series_points[{scene.nu, scene.mu}]))};
    bool extrapolated = false;
    const auto states =
        states_for(model, scene.nu, scene.mu, scene.restitution, scene.tau != 0.0, &extrapolated);
    for (const ModelState* s : states) p.states += (p.states.empty() ? "" : "; ") + s->text();
    p.warnings = extrapolations(model, states, scene.nu, scene.mu, scene.restitution);
    // Unsheared points feed g0 alone (figure 2); their windows are times the model has no law
    // for, so only Δt and L are chosen, by g0's laws.
    std::vector<Quantity> quantities;
    if (p.sheared)
      quantities.assign(kQuantities.begin(), kQuantities.end());
    else
      quantities = {Quantity::g0};

    double rate = 0.0;  // CPU seconds per particle-step: the slowest of the states
    double dt_cap = 1e300, box_floor = 0.0, box_top = scene.box, warmup = 0.0, floor = 0.0;
    for (const ModelState* s : states) {
      rate = std::max(rate, s->cpu_seconds_per_particle_step);
      dt_cap = std::min(dt_cap, s->dt_max);
      // Beyond the measured densities the box is not made smaller than the largest measured.
      box_floor = std::max(box_floor, extrapolated ? s->box_max : s->box_min);
      box_top = std::max(box_top, s->box_max);
      warmup = std::max(warmup, s->warmup_strain);
      floor = std::max(floor, s->window_floor);
    }
    p.file_particle_steps = particle_steps(run, file, p.sheared) * R;
    p.file_seconds = p.file_particle_steps * rate;
    p.file_worst_error = worst(states, quantities, file, runs, tolerance, confidence, nullptr);
    p.dt = file.dt;
    p.box = file.box;
    p.warmup = file.warmup;
    p.window = file.window;
    p.particle_steps = p.file_particle_steps;
    p.seconds = p.file_seconds;
    p.worst_error = p.file_worst_error;
    if (states.empty() || !(rate > 0.0)) {
      p.covered = false;
      p.note = "no model state applies: the file's settings are kept";
      continue;
    }
    if (extrapolated)
      p.note = "nu outside the measured densities: the nearest measured one, L >= " +
               significant(box_floor, 4);

    std::set<double> dts = {0.0025, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.04, file.dt};
    std::set<double> boxes = {20,  25,  30,  40,  50,  60,  70,  80,      100,
                              120, 150, 200, 250, 300, 400, 600, file.box};
    bool found = false;
    double best_seconds = 1e300;
    for (double dt : dts) {
      if (dt > dt_cap * (1 + 1e-9)) continue;
      for (double L : boxes) {
        if (L < box_floor * (1 - 1e-9) || L > box_top * (1 + 1e-9)) continue;
        Setting s{dt, L, p.sheared ? warmup : file.warmup, file.window};
        if (p.sheared) {
          // The shortest window whose statistics fit into what the biases leave of each
          // tolerance: K k / (sqrt(W R) L) <= tol − bias, at K = `confidence` standard errors.
          double needed = floor;
          bool feasible = true;
          for (const ModelState* state : states)
            for (Quantity q : quantities) {
              const auto& law = (*state)[q];
              if (!law.compared) continue;
              // The two bias terms alone: the error of an infinite window.
              const double bias = predicted_error(*state, q, dt, L, 1e300, 1.0);
              const double room = tolerance_of(q, tolerance) - bias;
              if (!(room > 0)) {
                feasible = false;
                continue;
              }
              const double root = confidence * law.statistics / (room * L);
              needed = std::max(needed, root * root / runs.of(q));
            }
          if (!feasible) continue;
          s.window = round_up(needed);
        } else {
          const double w = worst(states, quantities, s, runs, tolerance, confidence, nullptr);
          if (std::isfinite(w) && w > 1.0) continue;
        }
        double ps = 0;
        try {
          ps = particle_steps(run, s, p.sheared) * R;
        } catch (const engine::SceneError&) {
          continue;  // a box too small for the scene
        }
        if (ps * rate < best_seconds) {
          best_seconds = ps * rate;
          found = true;
          p.dt = s.dt;
          p.box = s.box;
          p.warmup = s.warmup;
          p.window = s.window;
          p.particle_steps = ps;
          p.seconds = ps * rate;
        }
      }
    }
    if (!found) {
      p.note = "no setting within the model's range reaches the tolerance: the file's are kept";
      continue;
    }
    p.worst_error = worst(states, quantities, {p.dt, p.box, p.warmup, p.window}, runs, tolerance,
                          confidence, &p.worst_quantity);
  }
  return proposals;
}

std::string adjusted_campaign_text(const std::string& original,
                                   const std::vector<ToleranceProposal>& proposals,
                                   const std::string& name, double tolerance, double confidence,
                                   const std::string& model_file) {
  // The [campaign] name line is replaced; everything else of the file is kept as written.
  std::istringstream in(original);
  std::ostringstream out;
  std::string line, section;
  bool renamed = false;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '[') section = line.substr(first);
    if (!renamed && section.rfind("[campaign]", 0) == 0 && first != std::string::npos &&
        line.compare(first, 4, "name") == 0 && line.find('=') != std::string::npos) {
      // A TOML string of the name as the reader takes it: control characters written out,
      // '"' and '\\' escaped.
      std::string quoted;
      for (const char c : runner::printable(name)) {
        if (c == '"' || c == '\\') quoted += '\\';
        quoted += c;
      }
      out << "name = \"" << quoted << "\"\n";
      renamed = true;
      continue;
    }
    out << line << "\n";
  }
  out << "\n# --- Written by spinshear plan --tolerance " << significant(100 * tolerance, 3)
      << "% --confidence " << significant(confidence, 3) << " with the accuracy model "
      << runner::printable(model_file)
      << "\n# (docs/accuracy.md): per grid point the cheapest dt, L, warm-up and window that "
         "the model\n# says reach the tolerance (beta_eff: twice it), its statistical error "
         "counted at\n# "
      << standard_errors(confidence) << ". Later overrides win.\n";
  for (const ToleranceProposal& p : proposals) {
    if (!p.covered) continue;
    const engine::Scene& scene = p.run->spec.scene;
    const double ts = p.run->spec.tau_scaled();
    out << "\n[[override]]  # " << p.run->grid << ", judged by " << p.states << "\n"
        << "where = { nu = " << significant(scene.nu, 12) << ", mu = " << significant(scene.mu, 12)
        << ", gamma_dot = " << significant(scene.gamma_dot, 12) << ", ";
    if (std::isfinite(ts))
      out << "tau_scaled = " << significant(ts, 12);
    else
      out << "tau = " << significant(scene.tau, 12);
    out << " }\nset = { dt = " << significant(p.dt, 6) << ", box = " << significant(p.box, 6);
    if (p.sheared)
      out << ", warmup_strain = " << significant(p.warmup, 6)
          << ", measure_strain = " << significant(p.window, 6);
    out << " }\n";
  }
  return out.str();
}

}  // namespace spinshear::planning
