#pragma once
// Error-targeted windows (docs/campaigns.md, "Windows that stop when they are accurate"): the
// window grows in chunks from measure_strain (the minimum) and stops at the first chunk boundary
// where the block average of every named observable has reached its relative standard error,
// or at max_measure_strain (the cap). The block estimates are those of the summaries
// (engine::OnlineBlocking): a target counts as met only when the estimate is converged, i.e.
// a plateau of the blocking levels was found with at least OnlineBlocking::kMinBlocks blocks.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/engine/measurement.hpp"

namespace spinshear::schema {

/// Observable name → relative standard error in (0, 1).
using TargetErrors = std::map<std::string, double, std::less<>>;

/// The names a target may name: every engine::Observable and g0, as the summaries call them.
std::vector<std::string> target_observable_names();

/// "Phi=0.03,sigma_plus=0.02" (sorted by name, each value in its shortest exact form): the text
/// of the runs table and of the registry value.
std::string target_text(const TargetErrors& targets);

/// Reads "sigma_plus=0.02,Phi=0.03" (what --target-error takes and a campaign's table becomes).
/// Throws engine::SceneError with key "target_error" naming the entry: an unknown observable
/// (with "did you mean"), a value that is not a number, <= 0 or >= 1, a name given twice, an
/// empty list.
TargetErrors parse_target_errors(std::string_view text);

/// One observable against its target.
struct TargetProgress {
  std::string observable;
  double target = 0;
  double error = 0;  ///< standard error / |mean| (inf when the mean is 0 or nothing is measured)
  bool converged = false;
  bool met() const { return converged && error <= target; }
};

/// The targets against the measurement so far (the block estimates the summary would store).
std::vector<TargetProgress> target_progress(const engine::Measurement& measurement,
                                            const TargetErrors& targets);
/// The same against a stored summary.
std::vector<TargetProgress> target_progress(const engine::Summary& summary,
                                            const TargetErrors& targets);
bool all_met(const std::vector<TargetProgress>& progress);
/// "sigma_plus 0.031/0.02, Phi 0.012/0.03 met": for status and notices.
std::string progress_text(const std::vector<TargetProgress>& progress);

/// Steps between two checks of the targets: a quarter of the minimum window, rounded up to
/// whole samples (at least one sample).
std::uint64_t target_chunk_steps(std::uint64_t minimum_steps, std::uint64_t sample_interval);
/// The end of the chunk in which a targeted window of `measured` steps stands: the minimum, then
/// every chunk after it (a boundary already reached counts as checked), at most the cap.
std::uint64_t next_check_steps(std::uint64_t measured, std::uint64_t minimum_steps,
                               std::uint64_t maximum_steps, std::uint64_t sample_interval);

}  // namespace spinshear::schema
