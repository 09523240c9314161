#pragma once
// Campaign files (docs/campaigns.md): a TOML file that names a grid of scenes, validated as a
// whole and expanded into one schema::RunSpec per run before anything runs.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "spinshear/runner/diagnostics.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/run_spec.hpp"

namespace spinshear::runner {

/// One expanded run: the canonical specification plus what the campaign says about running it
/// (which does not change results and so is not part of the run's identity).
struct PlannedRun {
  schema::RunSpec spec;
  double checkpoint_seconds = 600.0;         ///< wall-clock seconds between checkpoints
  std::uint64_t checkpoint_every_steps = 0;  ///< steps between checkpoints (0: by wall clock)
  std::string grid;                          ///< name of the grid block that produced the run
  std::vector<std::size_t> overrides;        ///< 1-based indices of the [[override]] blocks applied
  /// The grid point as an override's `where` sees it (before any override): the block's axes
  /// beyond ν, μ, γ̇ and the torque with their values, in the expansion's order.
  std::vector<std::pair<std::string, schema::ParameterValue>> point_axes;
  /// Every block that produced the run: `grid` first, then any other block that gave the same
  /// run (same id), in file order.
  std::vector<std::string> blocks;

  /// The id of the folder that holds the run: its own (spec.id()), or the id a store of
  /// identity version 1 has (adopt_stored_runs sets it).
  std::string stored_id;

  std::string id() const { return stored_id.empty() ? spec.id() : stored_id; }
  /// The canonical text its store holds (identity version 1 for an adopted store).
  std::string canonical() const {
    return stored_id.empty() ? spec.canonical() : spec.legacy_canonical();
  }
  std::uint64_t particle_count() const { return spec.scene.particle_count(); }
  std::uint64_t steps() const { return spec.protocol.total_steps(); }
  /// N × steps, the unit of cost (a double: campaigns reach 1e14).
  double particle_steps() const;
};

struct Campaign {
  std::string file;  ///< as given to the loader, used in messages
  std::string name;
  std::string description;
  std::uint64_t seed = 0;
  std::uint64_t replicas = 1;
  /// Whether `run` merges the complete run stores into DIR/campaign.sqlite when its runs end
  /// (a merge job on Slurm). Without the merge tables, fit, report, export and status read the
  /// folder; the merge serves SQL across runs (docs/campaigns.md). Changes no run.
  bool merge = true;
  std::vector<std::string> grids;  ///< names of the grid blocks, in file order
  /// The grid axes beyond ν, μ, γ̇ and the torque that a block has (restitution, dt, ...), in
  /// the registry's order.
  std::vector<std::string> other_axes;
  /// Unique by id, ordered by grid block, then ν, μ, γ̇, τ̃, the other axes, replica (not by the
  /// file's axis order, so reordering the file changes neither the runs nor their order).
  std::vector<PlannedRun> runs;
  std::vector<std::string> warnings;  ///< e.g. dense ν, duplicate grid points

  double particle_steps() const;
};

struct CampaignOptions {
  /// Refuse a plan or a run whose estimated memory is beyond this many bytes; 0: the machine's
  /// memory (/proc/meminfo).
  double max_memory_bytes = 0;
};

/// The memory one expanded run holds in a plan (its spec, id, grid name and indexes), for the
/// estimate of a plan before the grid is expanded: `spinshear plan` grew by 470 B per run from
/// 1e4 to 1e5 runs (peak RSS); doubled.
inline constexpr double kBytesPerPlannedRun = 1024.0;
/// The most runs a campaign may hold: each is a folder, a store and a process (or an array
/// task), and planning a million of them alone takes minutes. A larger study is several
/// campaigns.
inline constexpr double kMaxCampaignRuns = 100000.0;

/// The parameters of the runs' state (schema::state_parameters()) beyond ν, μ, γ̇, τ̃ and L whose
/// values differ between the campaign's runs (e, Δt, the friction rule, ...), in the registry's
/// order: the columns that plan, status and the run logs add.
std::vector<const schema::Parameter*> varying_parameters(const Campaign& campaign);
/// A parameter's stored value for a spec as listings show it: "0.9", "sign".
std::string value_text(const schema::Parameter& p, const schema::RunSpec& spec);

/// Reads, validates and expands a campaign file. Throws CampaignError listing every problem.
Campaign load_campaign(const std::filesystem::path& file, const CampaignOptions& options = {});
/// The same for text in memory; `file` is only used in messages.
Campaign parse_campaign(std::string_view text, const std::string& file,
                        const CampaignOptions& options = {});

/// The seed of every run of replica `replica`: derived from the campaign seed and the replica
/// only, so renaming the campaign or reordering its grid changes no run's seed (or id).
/// splitmix64(splitmix64(campaign_seed) + replica).
std::uint64_t run_seed(std::uint64_t campaign_seed, std::uint64_t replica);

}  // namespace spinshear::runner
