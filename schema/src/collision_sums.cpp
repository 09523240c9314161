#include "spinshear/schema/collision_sums.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace spinshear::schema {

namespace {

std::size_t roughness_cell(double beta) {
  if (beta < kRoughnessCellLow) return 0;
  if (beta >= kRoughnessCellLow + kRoughnessCellWidth * static_cast<double>(kRoughnessCells))
    return kRoughnessCells + 1;
  return std::min(static_cast<std::size_t>((beta - kRoughnessCellLow) / kRoughnessCellWidth),
                  kRoughnessCells - 1) +
         1;
}

std::uint64_t count_of(const Statement& s, int column) {
  return static_cast<std::uint64_t>(s.column_int(column));
}

std::int64_t as_key(std::size_t value) {
  return static_cast<std::int64_t>(value);
}

std::int64_t as_count(std::uint64_t value) {
  return static_cast<std::int64_t>(value);
}

// A stored REAL; NULL (how SQLite keeps a NaN) as NaN.
double real_of(const Statement& s, int column) {
  return s.is_null(column) ? std::numeric_limits<double>::quiet_NaN() : s.column_double(column);
}

}  // namespace

RunCollisionsBuilder::RunCollisionsBuilder(std::int64_t run, std::size_t theta_bins,
                                           std::size_t time_blocks, const CollisionRange& range)
    : run_(run) {
  if (theta_bins == 0) throw std::invalid_argument("impact-angle statistics need at least one bin");
  if (time_blocks == 0)
    throw std::invalid_argument("collision errors need at least one time block");
  c_.angle_bins.resize(theta_bins);
  c_.blocks.assign(time_blocks, CollisionBlock{std::vector<BlockBinSums>(theta_bins), {}});
  c_.roughness_histogram.assign(theta_bins, std::vector<std::uint64_t>(kRoughnessCells + 2, 0));
  betas_.resize(theta_bins);
  interference_counts_.assign(time_blocks * static_cast<std::size_t>(kCountedInterference), 0);
  scale_ = static_cast<double>(theta_bins) / (0.5 * std::numbers::pi);
  last_bin_ = static_cast<std::int64_t>(theta_bins) - 1;
  blocks_ = static_cast<std::int64_t>(time_blocks);
  set_span(range);
}

void RunCollisionsBuilder::set_span(const CollisionRange& range) {
  first_ = range.first_step_min;
  span_ = range.first_step_max - first_ + 1;
}

std::int64_t RunCollisionsBuilder::bin_of(double theta) const {
  if (std::isnan(theta)) return -1;
  const std::int64_t bin = std::min(static_cast<std::int64_t>(theta * scale_), last_bin_);
  if (bin < 0)
    throw std::runtime_error("collisions: theta outside [0, pi/2] in run " + std::to_string(run_));
  return bin;
}

namespace {
// β defined: a complete collision with ξ_t ≠ 0 before and a post state.
bool has_beta(bool complete, double pre_xi_t, double post_xi_t) {
  return complete && !std::isnan(pre_xi_t) && pre_xi_t != 0.0 && !std::isnan(post_xi_t);
}
}  // namespace

void RunCollisionsBuilder::add(const StoredCollision& row) {
  const std::int64_t bin = bin_of(row.theta);
  add_unblocked(bin, row.complete, row.pre.xi_t, row.post.xi_t);
  add_to_block(row.first_step, row.interference, bin, row.complete, row.pre.xi_t, row.post.xi_t);
}

void RunCollisionsBuilder::add_unblocked(std::int64_t bin, bool complete, double pre_xi_t,
                                         double post_xi_t) {
  ++c_.total;
  if (!complete) ++c_.incomplete;
  if (bin < 0) {
    ++c_.undefined_angle;
    return;
  }
  const auto ib = static_cast<std::size_t>(bin);
  ++c_.angle_bins[ib].angle_count;
  if (!has_beta(complete, pre_xi_t, post_xi_t)) return;
  const double beta = -post_xi_t / pre_xi_t;
  betas_[ib].push_back(beta);
  ++c_.roughness_histogram[ib][roughness_cell(beta)];
}

void RunCollisionsBuilder::add_to_block(std::int64_t first_step, std::int64_t interference,
                                        std::int64_t bin, bool complete, double pre_xi_t,
                                        double post_xi_t) {
  const std::int64_t block = std::min((first_step - first_) * blocks_ / span_, blocks_ - 1);
  CollisionBlock& b = c_.blocks.at(static_cast<std::size_t>(block));
  // n_int is small: counted in a flat array per block (maps at finish), larger ones in the map.
  if (interference >= 0 && interference < kCountedInterference)
    ++interference_counts_[static_cast<std::size_t>(block * kCountedInterference + interference)];
  else
    ++b.interference[interference];
  if (bin < 0) return;
  BlockBinSums& sums = b.bins[static_cast<std::size_t>(bin)];
  ++sums.angle_count;
  if (!has_beta(complete, pre_xi_t, post_xi_t)) return;
  const double beta = -post_xi_t / pre_xi_t;
  ++sums.roughness_count;
  sums.roughness_sum += beta;
  sums.slip_product += post_xi_t * pre_xi_t;
  sums.slip_squared += pre_xi_t * pre_xi_t;
}

RunCollisions RunCollisionsBuilder::finish() {
  for (std::size_t k = 0; k < c_.blocks.size(); ++k) {
    std::map<std::int64_t, std::uint64_t>& counts = c_.blocks[k].interference;
    for (std::int64_t n = 0; n < kCountedInterference; ++n)
      if (const std::uint64_t count =
              interference_counts_[k * static_cast<std::size_t>(kCountedInterference) +
                                   static_cast<std::size_t>(n)])
        counts[n] += count;
    // The run's P(n_int) is the sum of its blocks'.
    for (const auto& [n, count] : counts) c_.interference[n] += count;
  }
  interference_counts_.clear();
  for (std::size_t ib = 0; ib < betas_.size(); ++ib) {
    const std::vector<double>& v = betas_[ib];
    if (v.empty()) continue;
    AngleBinSums& sums = c_.angle_bins[ib];
    sums.roughness_count = v.size();
    double sum = 0.0;
    for (double beta : v) sum += beta;
    sums.roughness_mean = sum / static_cast<double>(v.size());
    double m2 = 0.0;
    for (double beta : v) m2 += (beta - sums.roughness_mean) * (beta - sums.roughness_mean);
    sums.roughness_m2 = m2;
  }
  betas_.clear();
  return std::move(c_);
}

// In rowid (collision_id) order: the rows of a merged run are contiguous, so the scan reads the
// run's pages in file order.
RunCollisions sum_collision_rows(Store& store, std::int64_t run, std::size_t theta_bins,
                                 std::size_t time_blocks) {
  // The run's count and window of first_step (collision_ranges, or its rows) first: the blocks
  // are spans of it.
  const CollisionRange range = collision_range(store, run);
  RunCollisionsBuilder sums(run, theta_bins, time_blocks, range);
  if (range.collisions == 0) return sums.finish();
  CollisionCursor rows(store, run, CollisionFields::statistics);
  StoredCollision row;
  while (rows.next(row)) sums.add(row);
  return sums.finish();
}

std::optional<RunCollisions> stored_collision_sums(Store& store, std::int64_t run,
                                                   std::size_t theta_bins,
                                                   std::size_t time_blocks) {
  if (!store.has_table("collision_sums")) return std::nullopt;
  Statement head = store.prepare(
      "SELECT theta_bins, time_blocks, collisions, undefined_angle, incomplete FROM "
      "collision_sums WHERE run = ?1");
  head.bind(1, run);
  if (!head.step() || count_of(head, 0) != theta_bins || count_of(head, 1) != time_blocks)
    return std::nullopt;
  RunCollisions c;
  c.total = count_of(head, 2);
  c.undefined_angle = count_of(head, 3);
  c.incomplete = count_of(head, 4);
  c.angle_bins.resize(theta_bins);
  c.blocks.assign(time_blocks, CollisionBlock{std::vector<BlockBinSums>(theta_bins), {}});
  c.roughness_histogram.assign(theta_bins, std::vector<std::uint64_t>(kRoughnessCells + 2, 0));
  auto checked = [&](std::int64_t value, std::size_t size, const char* what) {
    if (value < 0 || static_cast<std::uint64_t>(value) >= size)
      throw StoreError(store.path(), std::string("collision sums of run ") + std::to_string(run) +
                                         ": " + what + " " + std::to_string(value) +
                                         " outside [0, " + std::to_string(size) + ")");
    return static_cast<std::size_t>(value);
  };

  Statement angle = store.prepare(
      "SELECT bin, angle_count, roughness_count, roughness_mean, roughness_m2 FROM "
      "collision_angle_sums WHERE run = ?1");
  angle.bind(1, run);
  while (angle.step()) {
    AngleBinSums& a = c.angle_bins[checked(angle.column_int(0), theta_bins, "bin")];
    a.angle_count = count_of(angle, 1);
    a.roughness_count = count_of(angle, 2);
    a.roughness_mean = real_of(angle, 3);
    a.roughness_m2 = real_of(angle, 4);
  }
  Statement block = store.prepare(
      "SELECT block, bin, angle_count, roughness_count, roughness_sum, slip_product, "
      "slip_squared FROM collision_block_sums WHERE run = ?1");
  block.bind(1, run);
  while (block.step()) {
    CollisionBlock& b = c.blocks[checked(block.column_int(0), time_blocks, "block")];
    BlockBinSums& s = b.bins[checked(block.column_int(1), theta_bins, "bin")];
    s.angle_count = count_of(block, 2);
    s.roughness_count = count_of(block, 3);
    s.roughness_sum = real_of(block, 4);
    s.slip_product = real_of(block, 5);
    s.slip_squared = real_of(block, 6);
  }
  // The run's P(n_int) is the sum of its blocks'.
  Statement interference = store.prepare(
      "SELECT block, interference, collisions FROM collision_block_interference WHERE run = ?1");
  interference.bind(1, run);
  while (interference.step()) {
    const std::int64_t n = interference.column_int(1);
    const std::uint64_t collisions = count_of(interference, 2);
    c.blocks[checked(interference.column_int(0), time_blocks, "block")].interference[n] =
        collisions;
    c.interference[n] += collisions;
  }
  Statement cells =
      store.prepare("SELECT bin, cell, collisions FROM collision_roughness_cells WHERE run = ?1");
  cells.bind(1, run);
  while (cells.step()) {
    std::vector<std::uint64_t>& h =
        c.roughness_histogram[checked(cells.column_int(0), theta_bins, "bin")];
    h[checked(cells.column_int(1), h.size(), "cell")] = count_of(cells, 2);
  }
  return c;
}

void write_collision_sums(Store& store, std::int64_t run, const RunCollisions& c) {
  for (const char* table : kCollisionSumTables) {
    Statement remove = store.prepare(std::string("DELETE FROM ") + table + " WHERE run = ?1");
    remove.bind(1, run);
    remove.run();
  }
  Statement head = store.prepare("INSERT INTO collision_sums VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  head.bind(1, run).bind(2, as_key(c.angle_bins.size())).bind(3, as_key(c.blocks.size()));
  head.bind(4, as_count(c.total)).bind(5, as_count(c.undefined_angle));
  head.bind(6, as_count(c.incomplete));
  head.run();
  // Only what is not zero: a reader starts from zeros.
  Statement angle =
      store.prepare("INSERT INTO collision_angle_sums VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  for (std::size_t bin = 0; bin < c.angle_bins.size(); ++bin) {
    const AngleBinSums& a = c.angle_bins[bin];
    if (a.angle_count == 0 && a.roughness_count == 0) continue;
    angle.bind(1, run).bind(2, as_key(bin)).bind(3, as_count(a.angle_count));
    angle.bind(4, as_count(a.roughness_count)).bind(5, a.roughness_mean).bind(6, a.roughness_m2);
    angle.run();
  }
  Statement block =
      store.prepare("INSERT INTO collision_block_sums VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  Statement interference =
      store.prepare("INSERT INTO collision_block_interference VALUES (?1, ?2, ?3, ?4)");
  for (std::size_t k = 0; k < c.blocks.size(); ++k) {
    const CollisionBlock& b = c.blocks[k];
    for (std::size_t bin = 0; bin < b.bins.size(); ++bin) {
      const BlockBinSums& s = b.bins[bin];
      if (s.angle_count == 0 && s.roughness_count == 0) continue;
      block.bind(1, run).bind(2, as_key(k)).bind(3, as_key(bin)).bind(4, as_count(s.angle_count));
      block.bind(5, as_count(s.roughness_count)).bind(6, s.roughness_sum);
      block.bind(7, s.slip_product).bind(8, s.slip_squared);
      block.run();
    }
    for (const auto& [n, collisions] : b.interference) {
      interference.bind(1, run).bind(2, as_key(k)).bind(3, n).bind(4, as_count(collisions));
      interference.run();
    }
  }
  Statement cells = store.prepare("INSERT INTO collision_roughness_cells VALUES (?1, ?2, ?3, ?4)");
  for (std::size_t bin = 0; bin < c.roughness_histogram.size(); ++bin) {
    const std::vector<std::uint64_t>& h = c.roughness_histogram[bin];
    for (std::size_t cell = 0; cell < h.size(); ++cell) {
      if (h[cell] == 0) continue;
      cells.bind(1, run).bind(2, as_key(bin)).bind(3, as_key(cell)).bind(4, as_count(h[cell]));
      cells.run();
    }
  }
}

}  // namespace spinshear::schema
