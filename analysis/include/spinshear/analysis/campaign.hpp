#pragma once
// The read side of the stores (architecture.md: analysis reads the store). Loads every complete
// run of one or more run stores or merged campaign databases (same schema, one or many
// runs per file) through SQL, without re-simulating anything: the run's parameters, its block
// averages (raw and in Bagnold units, from the view summaries_bagnold), g0 refitted from the
// pair_distribution table, and the per-run sums of its collision statistics (physics.md §6–8).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/analysis/pair_distribution.hpp"
#include "spinshear/schema/collision_sums.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/run_store.hpp"

namespace spinshear::schema {
class Store;
}

namespace spinshear::analysis {

/// A mean with its error bar (one standard error). NaN mean: not available.
struct Estimate {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
  bool available() const { return std::isfinite(mean); }
};

/// One row of summaries_bagnold: a block-average estimate, raw and in Bagnold units (§6).
struct SummaryValue {
  std::string unit;  ///< engine::unit(Observable), e.g. "m/t^2"
  Estimate raw;
  Estimate bagnold;  ///< NaN when γ̇ = 0
  std::uint64_t blocks = 0;
  bool converged = false;
  /// The drift test of the window (physics.md §13): |drift_z| <= 3; nullopt when the window
  /// was too short to test or the run was stored before schema version 7.
  std::optional<bool> stationary;
  double drift_z = std::numeric_limits<double>::quiet_NaN();
};

// The per-run sums of the collision statistics and their binning live in the store's room
// (schema/collision_sums.hpp), which materialises them when a run completes.
using schema::AngleBinSums;
using schema::BlockBinSums;
using schema::CollisionBlock;
using schema::kRoughnessCellLow;
using schema::kRoughnessCells;
using schema::kRoughnessCellWidth;
using schema::RunCollisions;

/// Pools two bins exactly (Chan et al.'s parallel variance update).
AngleBinSums combine(const AngleBinSums& a, const AngleBinSums& b);

/// One run of a store: parameters, bookkeeping and results.
struct RunRecord {
  std::filesystem::path file;
  std::int64_t run = 0;  ///< runs.run: the key inside `file`
  std::string run_id;    ///< runs.run_id: the run's identity, unique across files
  std::uint64_t particles = 0;
  double nu = 0, nu_requested = 0, mu = 0, gamma_dot = 0, tau = 0;
  double tau_scaled = std::numeric_limits<double>::quiet_NaN();  ///< NaN when γ̇ = 0
  double box = 0, dt = 0;
  double restitution = 1.0;  ///< runs.restitution: normal restitution e (physics.md §2)
  /// The contact laws and the disk sizes (runs.normal_law, tangential_law,
  /// tangential_stiffness, size_distribution; physics.md §12): the seed's for older stores.
  std::string normal_law = "hooke", tangential_law = "coulomb";
  double tangential_stiffness = std::numeric_limits<double>::quiet_NaN();
  std::string size_distribution = "monodisperse";
  bool monodisperse() const { return size_distribution == "monodisperse"; }
  std::uint64_t replica = 0;
  std::string friction_rule;
  /// Every parameter of the run's state (schema::state_parameters()), by its runs column: the
  /// analysis tells runs apart by all of them, whichever the registry holds.
  std::map<std::string, schema::ParameterValue, std::less<>> state;
  schema::RunStatus status = schema::RunStatus::running;
  bool record_collisions = false, record_gr = false;
  double g0_fit_width = 0, gr_bin_width = 0;
  std::uint64_t warmup_steps = 0, measure_steps = 0, sample_interval = 0;
  std::uint64_t steps = 0;  ///< steps run (warm-up + window for a complete run)
  double wall_seconds = 0;  ///< wall clock of all the run's sessions
  double cpu_seconds = 0;   ///< CPU time of all the run's sessions (NaN when not stored)
  std::uint64_t samples = 0, gr_samples = 0;
  double max_overlap = 0, profile_deviation = 0;
  /// The window of g0's fit and the contact peak's half width [a] (run_results); NaN for runs
  /// stored before schema version 7 (peak width also NaN when there is no peak).
  double g0_window = std::numeric_limits<double>::quiet_NaN();
  double g0_peak_width = std::numeric_limits<double>::quiet_NaN();
  /// The warm-up was chosen by the drift test (warmup_strain = "auto"); warmup_steps is the one
  /// it took.
  bool warmup_auto = false;

  std::map<std::string, SummaryValue, std::less<>> summaries;  ///< by observable name
  /// g0 refitted from the pair_distribution rows with analysis::contact_value (weighted line over
  /// [2a, 2a + w], Poisson errors), when the run recorded g(r).
  std::optional<ContactValue> g0_pair_distribution;
  std::string g0_pair_distribution_note;    ///< why it is missing, when it is
  std::optional<RunCollisions> collisions;  ///< when the run recorded collisions (and asked for)

  const SummaryValue* summary(std::string_view observable) const;
  /// The names of the observables whose window drifts (stationary = 0), in summary order.
  std::vector<std::string> drifting() const;
  /// The run's window is stationary: σ_+, p and T_t pass their drift tests (the three an
  /// "auto" warm-up tests); nullopt when one of them is untested.
  std::optional<bool> stationary() const;
  /// The raw estimate of `observable`, or an unavailable one.
  Estimate raw(std::string_view observable) const;
  /// The Bagnold-normalised estimate of `observable` (summaries_bagnold), or an unavailable one.
  Estimate bagnold(std::string_view observable) const;
};

/// Which contact value the analysis calls g0 (Lun's theory, β_eff, figures 2, 5, 6).
enum class ContactEstimator {
  peak,  ///< summaries' g0: its window follows the contact peak (physics.md §6, the default)
  fit,   ///< summaries' g0_fit: the fixed window of g0_fit_width (spinshear before schema 7)
};

/// The --runs condition is not one SQL expression on the runs table, or it ran longer than its
/// time limit: a usage error, what() quotes it and says why.
class RunsConditionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct LoadOptions {
  /// Impact-angle bins over [0, π/2]; at the default (and the default time_blocks) the sums
  /// stored when each run completed are read instead of its rows.
  std::size_t theta_bins = schema::kStoredThetaBins;
  bool collisions = true;  ///< read the collision statistics (stored sums, or the rows)
  std::size_t time_blocks = schema::kStoredTimeBlocks;  ///< blocks in time per run (errors)
  /// An SQL condition on the `runs` table (e.g. "box = 200 AND replica < 2"); empty: every run.
  /// One expression: a ';' or a parenthesis it does not open is refused (RunsConditionError),
  /// and it is stopped after `runs_seconds` (a recursive query would never end).
  std::string runs_where;
  /// Told how far a read of more than two seconds is, at most every two seconds (may be empty).
  std::function<void(const std::string&)> progress;
  double runs_seconds = 10.0;  ///< the time limit of the runs_where query
  /// The contact value the analysis calls g0.
  ContactEstimator g0 = ContactEstimator::peak;
};

struct Campaign {
  std::vector<std::filesystem::path> files;
  std::vector<RunRecord> runs;       ///< complete runs, in file order then run key
  std::vector<std::string> notices;  ///< runs left out (not complete, duplicates) and why
  std::size_t theta_bins = 0;
};

/// Opens every file read-only and loads its complete runs. A run id met twice (the same run in
/// two files) is loaded once, with a notice. Throws schema::StoreError naming the file when it is
/// not a spinshear store, and std::invalid_argument when no file is given or theta_bins is 0.
Campaign load_campaign(const std::vector<std::filesystem::path>& files,
                       const LoadOptions& options = {});

/// The keys (runs.run) of the runs of `store` (opened from `file`) that satisfy `where`, the
/// condition of --runs with its guards (one expression, stopped after `seconds`:
/// RunsConditionError), in key order; every run's when `where` is empty. Any status.
std::vector<std::int64_t> matching_runs(schema::Store& store, const std::filesystem::path& file,
                                        const std::string& where, double seconds = 10.0);

/// One warning per run whose window is not stationary (RunRecord::stationary() false): its id,
/// file and parameters, and every observable that drifts with its z (physics.md §13).
std::vector<std::string> stationarity_warnings(const std::vector<RunRecord>& runs);

/// Reads "peak" or "fit" (--g0); throws std::invalid_argument naming the allowed values.
ContactEstimator parse_contact_estimator(std::string_view text);

/// The collision statistics of one run: counts, β moments per ϑ bin (two passes, so the
/// variance does not cancel), per time block, β's histogram and the n_int histogram. The sums
/// the store kept when the run completed, when they are for this binning; otherwise one pass
/// over the rows (another binning, a store of schema version 10 or older). Both give the same
/// bits (schema/collision_sums.hpp).
RunCollisions read_run_collisions(schema::Store& store, std::int64_t run, std::size_t theta_bins,
                                  std::size_t time_blocks = schema::kStoredTimeBlocks);

}  // namespace spinshear::analysis
