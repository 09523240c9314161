#include "spinshear/analysis/campaign.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <variant>
#include <vector>

#include "spinshear/schema/collision_sums.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::analysis {

namespace {

using schema::Statement;
using schema::Store;

// The user's condition on the runs table must be one expression: outside its string literals
// and quoted names, no ';' (SQLite would run the first statement and drop the rest silently) and
// no ')' it did not open (which would close the WHERE and append a clause of its own).
void check_runs_condition(const std::string& where) {
  int depth = 0;
  char quote = 0;
  for (const char c : where) {
    if (quote != 0) {
      if (c == quote) quote = 0;  // a doubled quote closes and reopens: the same to us
      continue;
    }
    if (c == '\'' || c == '"' || c == '`' || c == '[') {
      quote = c == '[' ? ']' : c;
    } else if (c == ';') {
      throw RunsConditionError("--runs \"" + where +
                               "\": one SQL condition on the runs table, without ';' (e.g. "
                               "\"box = 200 AND replica < 2\")");
    } else if (c == '(') {
      ++depth;
    } else if (c == ')' && --depth < 0) {
      throw RunsConditionError("--runs \"" + where +
                               "\": a ')' that the condition did not open: give one SQL "
                               "condition on the runs table (e.g. \"box = 200 AND replica < 2\")");
    }
  }
  if (quote != 0 || depth != 0)
    throw RunsConditionError("--runs \"" + where +
                             "\": an unclosed quote or parenthesis: give one SQL condition on "
                             "the runs table");
}

// The runs query with the user's condition; a condition SQLite refuses is named in the error.
Statement prepare_runs_query(Store& store, const std::filesystem::path& file,
                             const std::string& where, const std::string& sql) {
  try {
    return store.prepare(sql);
  } catch (const std::exception& error) {
    if (where.empty()) throw;
    throw RunsConditionError(file.string() + ": the runs condition (--runs) \"" + where +
                             "\" is not a valid SQL condition on the runs table: " + error.what());
  }
}

// The runs table as the analysis reads it, by column name: the store's bookkeeping columns and
// every column of the parameter registry, the same columns the write side fills
// (runner/run_row.hpp). A store opened read-only is not migrated: a registry column it lacks
// reads as the parameter's default (a store written before restitution existed holds only runs
// without damping, e = 1, physics.md §2), a bookkeeping column it lacks as NULL.
// The runs table's columns a RunRecord keeps as fields, by name and type (the state's columns
// follow from the registry). warmup_auto is NULL or absent for a numeric warm-up.
constexpr std::pair<const char*, double RunRecord::*> kRealColumns[] = {
    {"nu", &RunRecord::nu},
    {"nu_requested", &RunRecord::nu_requested},
    {"mu", &RunRecord::mu},
    {"gamma_dot", &RunRecord::gamma_dot},
    {"tau", &RunRecord::tau},
    {"tau_scaled", &RunRecord::tau_scaled},
    {"box", &RunRecord::box},
    {"dt", &RunRecord::dt},
    {"restitution", &RunRecord::restitution},
    {"g0_fit_width", &RunRecord::g0_fit_width},
    {"gr_bin_width", &RunRecord::gr_bin_width},
    {"wall_seconds", &RunRecord::wall_seconds},
    {"cpu_seconds", &RunRecord::cpu_seconds}};
constexpr std::pair<const char*, std::uint64_t RunRecord::*> kCountColumns[] = {
    {"N", &RunRecord::particles},
    {"replica", &RunRecord::replica},
    {"warmup_steps", &RunRecord::warmup_steps},
    {"measure_steps", &RunRecord::measure_steps},
    {"sample_interval", &RunRecord::sample_interval},
    {"steps", &RunRecord::steps}};
constexpr std::pair<const char*, std::string RunRecord::*> kTextColumns[] = {
    {"run_id", &RunRecord::run_id},
    {"friction_rule", &RunRecord::friction_rule},
    {"normal_law", &RunRecord::normal_law},
    {"tangential_law", &RunRecord::tangential_law},
    {"size_distribution", &RunRecord::size_distribution}};
constexpr std::pair<const char*, bool RunRecord::*> kFlagColumns[] = {
    {"record_collisions", &RunRecord::record_collisions},
    {"record_gr", &RunRecord::record_gr},
    {"warmup_auto", &RunRecord::warmup_auto}};

class RunsColumns {
 public:
  explicit RunsColumns(Store& store) {
    std::set<std::string, std::less<>> present;
    Statement info = store.prepare("SELECT name FROM pragma_table_info('runs')");
    while (info.step()) present.insert(info.column_text(0));
    for (const char* name : {"run", "run_id", "N", "nu", "status", "steps", "wall_seconds",
                             "cpu_seconds", "warmup_auto"})
      if (present.contains(name)) add(name);
    for (const schema::Parameter& p : schema::parameters()) {
      if (p.column.empty() || index_.contains(p.column)) continue;
      if (present.contains(p.column))
        add(p.column);
      else
        defaults_.emplace(p.column, p.default_value);
    }
  }
  /// "run, run_id, ...": the columns to select, in the order the readers below expect.
  const std::string& select_list() const { return select_; }

  double real(const Statement& row, std::string_view name) const {
    if (const int* column = find(name)) return row.column_double(*column);
    const schema::ParameterValue value = fallback(name);
    if (const auto* real = std::get_if<double>(&value)) return *real;
    if (const auto* count = std::get_if<std::uint64_t>(&value)) return static_cast<double>(*count);
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::uint64_t count(const Statement& row, std::string_view name) const {
    if (const int* column = find(name)) return static_cast<std::uint64_t>(row.column_int(*column));
    const schema::ParameterValue value = fallback(name);
    if (const auto* count = std::get_if<std::uint64_t>(&value)) return *count;
    return 0;
  }
  bool flag(const Statement& row, std::string_view name) const {
    if (const int* column = find(name)) return row.column_int(*column) != 0;
    const schema::ParameterValue value = fallback(name);
    return std::holds_alternative<bool>(value) && std::get<bool>(value);
  }
  std::string text(const Statement& row, std::string_view name) const {
    if (const int* column = find(name)) return row.column_text(*column);
    const schema::ParameterValue value = fallback(name);
    return std::holds_alternative<std::string>(value) ? std::get<std::string>(value) : "";
  }

 private:
  void add(const std::string& name) {
    select_ += (select_.empty() ? "" : ", ") + name;
    index_.emplace(name, static_cast<int>(index_.size()));
  }
  const int* find(std::string_view name) const {
    const auto it = index_.find(name);
    return it == index_.end() ? nullptr : &it->second;
  }
  schema::ParameterValue fallback(std::string_view name) const {
    const auto it = defaults_.find(name);
    return it == defaults_.end() ? schema::ParameterValue{} : it->second;
  }
  std::string select_;
  std::map<std::string, int, std::less<>> index_;
  std::map<std::string, schema::ParameterValue, std::less<>> defaults_;
};

Estimate estimate_of(const Statement& s, int mean_column, int error_column) {
  Estimate e;
  e.mean = s.column_double(mean_column);
  e.error = s.column_double(error_column);
  return e;
}

void read_summaries(Store& store, RunRecord& record) {
  // The drift test's columns (schema 7) from the table itself: the view summaries_bagnold of
  // 0001 does not carry them. NULL where a store was written before.
  const bool drift = store.has_column("summaries", "stationary");
  Statement s = store.prepare(
      "SELECT b.observable, b.unit, b.mean, b.stderr, b.mean_tilde, b.stderr_tilde, b.blocks, "
      "b.converged, " +
      std::string(drift ? "s.stationary, s.drift_z" : "NULL, NULL") +
      " FROM summaries_bagnold AS b JOIN summaries AS s ON s.run = b.run AND s.observable = "
      "b.observable WHERE b.run = ?1");
  s.bind(1, record.run);
  while (s.step()) {
    SummaryValue value;
    value.unit = s.column_text(1);
    value.raw = estimate_of(s, 2, 3);
    value.bagnold = estimate_of(s, 4, 5);
    value.blocks = static_cast<std::uint64_t>(s.column_int(6));
    value.converged = s.column_int(7) != 0;
    if (!s.is_null(8)) value.stationary = s.column_int(8) != 0;
    value.drift_z = s.column_double(9);
    record.summaries.emplace(s.column_text(0), value);
  }
}

// A run stored before schema 7 has one contact value, the fixed-window fit: it is g0_fit. With
// `use` = fit, g0_fit is what the analysis calls g0. Returns true for such an older run.
bool choose_contact_value(RunRecord& record, ContactEstimator use) {
  auto& summaries = record.summaries;
  const bool older = summaries.contains("g0") && !summaries.contains("g0_fit");
  if (older) {
    summaries.emplace("g0_fit", summaries.at("g0"));
    summaries.erase("g0");
  }
  if (use == ContactEstimator::fit) {
    summaries.erase("g0");
    if (auto it = summaries.find("g0_fit"); it != summaries.end())
      summaries.emplace("g0", it->second);
  }
  return older;
}

void read_run_results(Store& store, RunRecord& record) {
  const bool window = store.has_column("run_results", "g0_window");
  Statement s = store.prepare("SELECT samples, gr_samples, max_overlap, profile_deviation, " +
                              std::string(window ? "g0_window, g0_peak_width" : "NULL, NULL") +
                              " FROM run_results WHERE run = ?1");
  s.bind(1, record.run);
  if (!s.step()) return;
  record.g0_window = s.column_double(4);
  record.g0_peak_width = s.column_double(5);
  record.samples = static_cast<std::uint64_t>(s.column_int(0));
  record.gr_samples = static_cast<std::uint64_t>(s.column_int(1));
  record.max_overlap = s.column_double(2);
  // Without shear it is undefined (stored as 0 in a NOT NULL column): NaN, an empty cell.
  record.profile_deviation =
      record.gamma_dot > 0 ? s.column_double(3) : std::numeric_limits<double>::quiet_NaN();
}

// §6: g0 again, from the stored pair counts, by the weighted straight-line fit of
// analysis::contact_value over [2a, 2a + w] with w the run's own g0_fit_width.
void read_pair_distribution(Store& store, RunRecord& record) {
  if (!record.record_gr || record.gr_samples == 0) {
    record.g0_pair_distribution_note = "the run recorded no g(r)";
    return;
  }
  Statement s =
      store.prepare("SELECT bin, r, count FROM pair_distribution WHERE run = ?1 ORDER BY bin");
  s.bind(1, record.run);
  std::vector<double> counts;
  double r_min = 0.0;
  bool first = true;
  while (s.step()) {
    const std::int64_t bin = s.column_int(0);
    if (bin < 0)
      throw std::runtime_error("pair_distribution: negative bin in " + record.file.string());
    if (first) {
      r_min = s.column_double(1) - record.gr_bin_width * (0.5 + static_cast<double>(bin));
      first = false;
    }
    if (counts.size() <= static_cast<std::size_t>(bin))
      counts.resize(static_cast<std::size_t>(bin) + 1, 0.0);
    counts[static_cast<std::size_t>(bin)] = static_cast<double>(s.column_int(2));
  }
  if (counts.empty()) {
    record.g0_pair_distribution_note = "the pair_distribution table has no rows for the run";
    return;
  }
  try {
    const auto bins =
        normalise_pair_distribution(counts, std::max(0.0, r_min), record.gr_bin_width,
                                    record.gr_samples, record.particles, record.box * record.box);
    record.g0_pair_distribution = contact_value(bins, 1.0, record.g0_fit_width);
  } catch (const std::invalid_argument& error) {
    record.g0_pair_distribution_note = error.what();
  }
}

}  // namespace

AngleBinSums combine(const AngleBinSums& a, const AngleBinSums& b) {
  AngleBinSums c;
  c.angle_count = a.angle_count + b.angle_count;
  c.roughness_count = a.roughness_count + b.roughness_count;
  if (c.roughness_count == 0) return c;
  const double na = static_cast<double>(a.roughness_count);
  const double nb = static_cast<double>(b.roughness_count);
  const double n = na + nb;
  const double delta = b.roughness_mean - a.roughness_mean;
  c.roughness_mean = a.roughness_mean + delta * nb / n;
  c.roughness_m2 = a.roughness_m2 + b.roughness_m2 + delta * delta * na * nb / n;
  return c;
}

const SummaryValue* RunRecord::summary(std::string_view observable) const {
  const auto it = summaries.find(observable);
  return it == summaries.end() ? nullptr : &it->second;
}

Estimate RunRecord::raw(std::string_view observable) const {
  const SummaryValue* value = summary(observable);
  return value ? value->raw : Estimate{};
}

Estimate RunRecord::bagnold(std::string_view observable) const {
  const SummaryValue* value = summary(observable);
  return value ? value->bagnold : Estimate{};
}

std::vector<std::string> RunRecord::drifting() const {
  std::vector<std::string> names;
  for (const auto& [name, value] : summaries)
    if (value.stationary && !*value.stationary) names.push_back(name);
  return names;
}

std::optional<bool> RunRecord::stationary() const {
  bool all = true;
  for (const engine::Observable o : engine::kSteadyStateObservables) {
    const SummaryValue* value = summary(std::string(engine::name(o)));
    if (value == nullptr || !value->stationary) return std::nullopt;
    all = all && *value->stationary;
  }
  return all;
}

// §7–8: what the run's completion stored (30 bins of ϑ, 16 time blocks, the defaults), or one
// pass over its rows in collision_id order (schema/collision_sums.hpp), with the same
// arithmetic in the same order: the same bits either way.
RunCollisions read_run_collisions(Store& store, std::int64_t run, std::size_t theta_bins,
                                  std::size_t time_blocks) {
  if (std::optional<RunCollisions> stored =
          schema::stored_collision_sums(store, run, theta_bins, time_blocks))
    return std::move(*stored);
  return schema::sum_collision_rows(store, run, theta_bins, time_blocks);
}

std::vector<std::string> stationarity_warnings(const std::vector<RunRecord>& runs) {
  std::vector<std::string> lines;
  for (const RunRecord& r : runs) {
    const std::optional<bool> stationary = r.stationary();
    if (!stationary || *stationary) continue;
    // The verdict's observables with their z; the others' drifts only as information.
    std::string drifting, others;
    for (const std::string& name : r.drifting()) {
      const bool decides = std::any_of(
          engine::kSteadyStateObservables.begin(), engine::kSteadyStateObservables.end(),
          [&](engine::Observable o) { return engine::name(o) == name; });
      std::string& list = decides ? drifting : others;
      list += fmt::format("{}{} (z = {:.2g})", list.empty() ? "" : ", ", name,
                          r.summary(name)->drift_z);
    }
    lines.push_back(fmt::format(
        "run {} ({}: nu = {:g}, mu = {:g}, gamma_dot = {:g}, tau = {:g}, box = {:g}, replica {}, "
        "warm-up {} steps{}): its window is not stationary: {} drift beyond 3 standard errors "
        "between the window's first and last thirds (physics.md §13){}; a longer warm-up "
        "(warmup_strain = \"auto\"), a longer window or a larger box",
        r.run_id, r.file.string(), r.nu_requested, r.mu, r.gamma_dot, r.tau, r.box, r.replica,
        r.warmup_steps, r.warmup_auto ? ", auto" : "", drifting,
        others.empty() ? "" : "; also, as information: " + others));
  }
  return lines;
}

ContactEstimator parse_contact_estimator(std::string_view text) {
  if (text == "peak") return ContactEstimator::peak;
  if (text == "fit") return ContactEstimator::fit;
  throw std::invalid_argument(
      "--g0 must be 'peak' (the window follows the contact peak) or "
      "'fit' (the fixed window of g0_fit_width), got '" +
      std::string(text) + "'");
}

std::vector<std::int64_t> matching_runs(Store& store, const std::filesystem::path& file,
                                        const std::string& where, double seconds) {
  std::optional<schema::QueryDeadline> deadline;
  if (!where.empty()) {
    check_runs_condition(where);
    deadline.emplace(store, seconds);
  }
  Statement runs = prepare_runs_query(
      store, file, where,
      "SELECT run FROM runs" + (where.empty() ? std::string() : " WHERE (" + where + ")") +
          " ORDER BY run");
  std::vector<std::int64_t> keys;
  try {
    while (runs.step()) keys.push_back(runs.column_int(0));
  } catch (const schema::StoreError&) {
    if (!deadline || !deadline->passed()) throw;
    throw RunsConditionError(file.string() + ": the runs condition (--runs) \"" + where +
                             "\" ran longer than " + fmt::format("{:g}", seconds) +
                             " s on the runs table and was stopped: give a plain condition on "
                             "its columns (e.g. \"box = 200 AND replica < 2\")");
  }
  return keys;
}

Campaign load_campaign(const std::vector<std::filesystem::path>& files,
                       const LoadOptions& options) {
  if (files.empty()) throw std::invalid_argument("no store given: name one or more store files");
  if (options.theta_bins == 0) throw std::invalid_argument("theta bins must be >= 1");
  Campaign campaign;
  campaign.files = files;
  campaign.theta_bins = options.theta_bins;
  std::set<std::string> seen;
  for (const auto& file : files) {
    if (!std::filesystem::exists(file))
      throw schema::StoreError(file,
                               "no such file: give the path of a run store or campaign database");
    schema::StoreOptions store_options;
    store_options.read_only = true;
    store_options.create = false;
    Store store(file, store_options);
    const RunsColumns columns(store);
    std::optional<schema::QueryDeadline> deadline;
    if (!options.runs_where.empty()) {
      check_runs_condition(options.runs_where);
      deadline.emplace(store, options.runs_seconds);
    }
    Statement runs = prepare_runs_query(
        store, file, options.runs_where,
        "SELECT " + columns.select_list() + " FROM runs" +
            (options.runs_where.empty() ? std::string() : " WHERE (" + options.runs_where + ")") +
            " ORDER BY run");
    std::vector<RunRecord> here;
    std::size_t not_complete = 0;
    std::string not_complete_ids;
    auto next_run = [&]() {
      try {
        return runs.step();
      } catch (const schema::StoreError& e) {
        if (!deadline || !deadline->passed()) throw;
        throw RunsConditionError(
            file.string() + ": the runs condition (--runs) \"" + options.runs_where +
            "\" ran longer than " + fmt::format("{:g}", options.runs_seconds) +
            " s on the runs table and was stopped: give a plain condition on its columns (e.g. "
            "\"box = 200 AND replica < 2\")");
      }
    };
    while (next_run()) {
      RunRecord r;
      r.file = file;
      r.run = static_cast<std::int64_t>(columns.count(runs, "run"));
      for (const auto& [column, field] : kRealColumns) r.*field = columns.real(runs, column);
      for (const auto& [column, field] : kCountColumns) r.*field = columns.count(runs, column);
      for (const auto& [column, field] : kTextColumns) r.*field = columns.text(runs, column);
      for (const auto& [column, field] : kFlagColumns) r.*field = columns.flag(runs, column);
      for (const schema::Parameter* p : schema::state_parameters()) {
        switch (p->column_type) {
          case schema::ColumnType::real:
            r.state[p->column] = columns.real(runs, p->column);
            break;
          case schema::ColumnType::integer:
            r.state[p->column] = columns.count(runs, p->column);
            break;
          case schema::ColumnType::text:
            r.state[p->column] = columns.text(runs, p->column);
            break;
        }
      }
      r.status = schema::parse_run_status(columns.text(runs, "status"), file, r.run_id);
      // NULL unless the spring (physics.md §12), whatever an older store's default would say.
      if (r.tangential_law == "spring")
        r.tangential_stiffness = columns.real(runs, "tangential_stiffness");
      if (r.status != schema::RunStatus::complete) {
        ++not_complete;
        not_complete_ids += (not_complete_ids.empty() ? "" : ", ") + r.run_id + " (" +
                            std::string(schema::to_string(r.status)) + ")";
        continue;
      }
      if (!seen.insert(r.run_id).second) {
        campaign.notices.push_back(file.string() + ": run " + r.run_id +
                                   " was already loaded from an earlier file; using that copy");
        continue;
      }
      here.push_back(std::move(r));
    }
    runs = Statement();
    deadline.reset();  // the reads below are the tool's own
    if (not_complete > 0) {
      campaign.notices.push_back(file.string() + ": " + std::to_string(not_complete) +
                                 " run(s) not complete, left out: " + not_complete_ids +
                                 " (finish them, e.g. rerun the same command, to include them)");
    }
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    auto last_report = start;
    std::size_t done = 0;
    std::uint64_t rows = 0;
    std::size_t older = 0;
    for (RunRecord& r : here) {
      read_summaries(store, r);
      if (choose_contact_value(r, options.g0)) ++older;
      read_run_results(store, r);
      read_pair_distribution(store, r);
      if (options.collisions && r.record_collisions) {
        r.collisions = read_run_collisions(store, r.run, options.theta_bins, options.time_blocks);
        rows += r.collisions->total;
      }
      campaign.runs.push_back(std::move(r));
      ++done;
      // Long reads say how far they are, at most every two seconds.
      const auto now = Clock::now();
      if (options.progress &&
          (now - last_report > std::chrono::seconds(2) || done == here.size()) &&
          now - start > std::chrono::seconds(2)) {
        last_report = now;
        options.progress(fmt::format("{}: read {} of {} runs ({:.3g} collisions) in {:.0f} s",
                                     file.string(), done, here.size(), static_cast<double>(rows),
                                     std::chrono::duration<double>(now - start).count()));
      }
    }
    if (older > 0 && options.g0 == ContactEstimator::peak)
      campaign.notices.push_back(
          file.string() + ": " + std::to_string(older) +
          " run(s) stored before g0 followed the contact peak (schema version 7): their g0 is "
          "the fixed-window fit, read as g0_fit, and they have no g0 (give --g0 fit to use the "
          "fixed-window fit for every run, or run them again)");
  }
  return campaign;
}

}  // namespace spinshear::analysis
