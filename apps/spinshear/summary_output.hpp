#pragma once
// Summaries of one run as JSON (machine-readable) or as a readable table.
#include <nlohmann/json.hpp>
#include <ostream>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/run_spec.hpp"

namespace spinshear::apps {

struct RunFacts {
  std::uint64_t steps = 0;  ///< steps run by this process
  /// The warm-up the window started after (an auto warm-up's: the one it took).
  std::uint64_t warmup_steps = 0;
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  std::uint64_t neighbour_builds = 0;
};

/// `schema_version` of simulate --json (docs/python.md): bumped whenever a key is added,
/// renamed or removed or a value changes meaning. 1: the first with units, tau_scaled and the
/// Bagnold values. 2: g0 is the contact value with its window tied to the contact peak (its
/// window, peak_width, stability), g0_fit the fixed-window fit of version 1's g0, and every
/// estimate carries its drift test (stationary, drift, drift_stderr, drift_z).
inline constexpr int kSummaryJsonSchemaVersion = 2;

/// The run's parameters under the registry's JSON keys, the summary and the facts; `units`
/// names the unit of every number (of mean and stderr for an estimate), from the registry and
/// the observables.
nlohmann::json summary_json(const schema::RunSpec& spec, const engine::Summary& summary,
                            const RunFacts& facts);
/// The facts of a run's result.
RunFacts run_facts(const runner::RunResult& result);
/// What `simulate --json` prints: summary_json of the result, its run id and, with a store
/// (`db` not empty), the store's facts, and a targeted window's outcome.
nlohmann::json simulate_json(const schema::RunSpec& spec, const runner::RunResult& result,
                             const std::string& db);

/// The header names ν, μ, γ̇, τ̃, L, Δt and every other state parameter of the registry that is not
/// at its default (", restitution = 0.9").
void print_summary_table(std::ostream& out, const schema::RunSpec& spec,
                         const engine::Summary& summary, const RunFacts& facts);

}  // namespace spinshear::apps
