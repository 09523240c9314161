#pragma once
// What a checkpoint holds (checkpoint.cpp): the engine's state, the measurement's window and its
// series as plain data, walked field by field in one order by every archive
// (checkpoint_archive.hpp). The sections below are shared by the current format (transfer_all)
// and the formats 1 to 3 it migrates (read_raw_format, checkpoint_legacy.cpp).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "checkpoint_archive.hpp"
#include "spinshear/engine/checkpoint.hpp"

namespace spinshear::engine::checkpoint_io {

using Levels = std::vector<OnlineBlocking::Level>;
// A DriftSeries's exact state as plain data.
struct Drift {
  std::vector<double> block_sums;
  DriftSeries::Pending pending;
};
constexpr std::size_t kRungs = ContactLadder::kRungs;

// The series of a measurement as plain data, for the archives: the blocking levels and drift
// series of every observable and of g0_fit, and the contact-value ladder (ContactValueState).
struct Series {
  std::array<Levels, kObservableCount> levels;
  Levels g0;
  std::array<Drift, kObservableCount> drift;
  Drift g0_drift;
  std::vector<std::uint64_t> ladder_counts;
  std::array<Levels, kRungs> ladder_levels;
  std::array<Drift, kRungs> ladder_drift;
  std::uint64_t ladder_evaluations = 0;
};

Series series_of(const MeasurementState& m, const ContactValueState& c);

// Every value read is checked before anything is restored: a flipped bit that the CRC missed
// (or a blob of formats 1 to 3, which have none) is refused by name, not simulated.
void validate(const EngineState& s, const Series& series, const MeasurementState& m,
              const Simulation& simulation);

// Formats 1 to 3 (checkpoint_legacy.cpp), read and migrated to the current state.
void read_raw_format(Reader& r, std::uint32_t version, EngineState& s, Series& series,
                     MeasurementState& m);

// The step, the first `fields` of the particles' fields and the neighbour list's state: every
// format begins so (formats 1 to 3 without the radius).
template <class Archive>
void transfer_head(Archive& a, EngineState& s, std::size_t fields) {
  static constexpr const char* kFieldNames[] = {"x",  "y",  "vx",     "vy",    "omega",
                                                "fx", "fy", "torque", "radius"};
  static_assert(std::size(kFieldNames) == Particles::kFields.size());
  a.scalar("step", s.step);
  for (std::size_t k = 0; k < fields; ++k)
    a.vector(kFieldNames[k], s.particles.*Particles::kFields[k]);
  a.vector("pair_first", s.pair_first);
  a.vector("pair_second", s.pair_second);
  a.vector("peculiar_dx", s.peculiar_dx);
  a.vector("peculiar_dy", s.peculiar_dy);
  a.scalar("max_peculiar_sq", s.max_peculiar_sq);
  a.scalar("list_build_step", s.list_build_step);
  a.scalar("list_builds", s.list_builds);
}

template <class Archive, class Kinematics>
void transfer_kinematics(Archive& a, Kinematics& k) {
  a.scalar("kx", k.kx);
  a.scalar("ky", k.ky);
  a.scalar("xi_n", k.xi_n);
  a.scalar("xi_t", k.xi_t);
}

// An open collision; its energy books from format 4 on.
template <class Archive, class Collision>
void transfer_collision(Archive& a, Collision& c, bool with_books) {
  a.scalar("i", c.i);
  a.scalar("j", c.j);
  a.scalar("first_step", c.first_step);
  transfer_kinematics(a, c.pre);
  a.scalar("max_overlap", c.max_overlap);
  a.scalar("interference", c.interference);
  a.flag("ignored", c.ignored);
  if (!with_books) return;
  a.scalar("friction_work", c.friction_work);
  a.scalar("normal_work", c.normal_work);
}

template <class Archive, class Level>
void transfer_level(Archive& a, Level& level) {
  a.scalar("sum", level.sum);
  a.scalar("sum_sq", level.sum_sq);
  a.scalar("count", level.count);
  a.scalar("pending", level.pending);
  a.flag("has_pending", level.has_pending);
}

template <class Archive>
void transfer_blocking(Archive& a, const char* name, Levels& levels) {
  a.records(name, levels, [](auto& archive, auto& level) { transfer_level(archive, level); });
}

template <class Archive>
void transfer_drift(Archive& a, const char* name, Drift& d) {
  a.vector(name, d.block_sums);
  a.scalar("sum", d.pending.sum);
  a.scalar("count", d.pending.count);
  a.scalar("block_length", d.pending.block_length);
}

// The window's sums; the disks' areas from format 4 on.
template <class Archive>
void transfer_sums(Archive& a, MeasurementState& m, bool with_area) {
  a.vector("gr_counts", m.gr_counts);
  a.scalar("gr_samples", m.gr_samples);
  a.scalar("samples", m.samples);
  a.scalar("max_overlap", m.max_overlap);
  a.vector("profile_vx", m.profile_vx);
  a.vector("profile_omega", m.profile_omega);
  a.vector("profile_count", m.profile_count);
  if (with_area) a.vector("profile_area", m.profile_area);
}

// The drift series and the contact-value ladder (format 3 on), the ladder's blocking levels by
// `levels(name, levels)`.
template <class Archive, class LevelsTransfer>
void transfer_drift_and_ladder(Archive& a, Series& series, LevelsTransfer&& levels) {
  for (Drift& drift : series.drift) transfer_drift(a, "drift_block_sums", drift);
  transfer_drift(a, "g0_drift_block_sums", series.g0_drift);
  a.vector("ladder_counts", series.ladder_counts);
  for (Levels& rung : series.ladder_levels) levels("ladder_g0", rung);
  for (Drift& drift : series.ladder_drift) transfer_drift(a, "ladder_drift_block_sums", drift);
  a.scalar("ladder_evaluations", series.ladder_evaluations);
}

// The one list of what a checkpoint of the current format holds, in order, for writing, reading
// and its layout.
template <class Archive>
void transfer_all(Archive& a, EngineState& s, Series& series, MeasurementState& m) {
  transfer_head(a, s, Particles::kFields.size());
  a.vector("storage_ids", s.storage_ids);
  a.vector("history_pairs", s.history.pairs);
  a.vector("history_values", s.history.values);
  a.flag("tracking", s.tracking);
  a.vector("pair_slot", s.pair_slot);
  a.records("open_collisions", s.open_collisions,
            [](auto& archive, auto& c) { transfer_collision(archive, c, true); });
  a.vector("free_slots", s.free_slots);
  std::uint64_t observables = kObservableCount;
  a.scalar("observables", observables);
  if (observables != kObservableCount)
    corrupt("it has " + std::to_string(observables) + " observables, this build " +
            std::to_string(kObservableCount));
  for (std::size_t k = 0; k < kObservableCount; ++k)
    transfer_blocking(a, std::string(name(static_cast<Observable>(k))).c_str(), series.levels[k]);
  transfer_blocking(a, "g0", series.g0);
  transfer_sums(a, m, true);
  transfer_drift_and_ladder(
      a, series, [&a](const char* name, Levels& levels) { transfer_blocking(a, name, levels); });
}

}  // namespace spinshear::engine::checkpoint_io
