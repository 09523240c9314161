#include "spinshear/schema/snapshot_store.hpp"

#include <bit>
#include <cstring>
#include <limits>
#include <string>

namespace spinshear::schema {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the snapshots table stores little-endian doubles; add a byte swap here");

std::vector<std::uint8_t> to_blob(const std::vector<double>& values) {
  std::vector<std::uint8_t> blob(values.size() * sizeof(double));
  if (!values.empty()) std::memcpy(blob.data(), values.data(), blob.size());
  return blob;
}

std::vector<double> from_blob(const std::vector<std::uint8_t>& blob, std::size_t n, Store& store,
                              const char* column) {
  if (blob.size() != n * sizeof(double))
    throw StoreError(store.path(), std::string("snapshots.") + column + " holds " +
                                       std::to_string(blob.size()) + " bytes, not " +
                                       std::to_string(n) + " doubles");
  std::vector<double> values(n);
  if (n > 0) std::memcpy(values.data(), blob.data(), blob.size());
  return values;
}

std::int64_t as_int(std::uint64_t value) {
  return static_cast<std::int64_t>(
      std::min<std::uint64_t>(value, std::numeric_limits<std::int64_t>::max()));
}

}  // namespace

void write_frame(Store& store, std::int64_t run, const Frame& frame) {
  Statement s = store.prepare(
      "INSERT OR REPLACE INTO snapshots (run, step, time, strain, box, lees_edwards_offset, N, "
      "final, x, y, vx, vy, omega) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  const engine::Particles& p = frame.particles;
  s.bind(1, run)
      .bind(2, as_int(frame.step))
      .bind(3, frame.time)
      .bind(4, frame.strain)
      .bind(5, frame.box)
      .bind(6, frame.offset)
      .bind(7, static_cast<std::int64_t>(p.size()))
      .bind(8, std::int64_t{frame.final ? 1 : 0});
  // Bound without a copy (SQLITE_STATIC): the blobs must live until the statement has run.
  const std::vector<std::uint8_t> blobs[] = {to_blob(p.x), to_blob(p.y), to_blob(p.vx),
                                             to_blob(p.vy), to_blob(p.omega)};
  int index = 9;
  for (const std::vector<std::uint8_t>& blob : blobs)
    s.bind(index++, std::span<const std::uint8_t>(blob));
  s.run();
}

std::vector<Frame> list_frames(Store& store, std::int64_t run) {
  Statement s = store.prepare(
      "SELECT step, time, strain, box, lees_edwards_offset, final FROM snapshots WHERE run = ? "
      "ORDER BY step");
  s.bind(1, run);
  std::vector<Frame> frames;
  while (s.step()) {
    Frame f;
    f.step = static_cast<std::uint64_t>(s.column_int(0));
    f.time = s.column_double(1);
    f.strain = s.column_double(2);
    f.box = s.column_double(3);
    f.offset = s.column_double(4);
    f.final = s.column_int(5) != 0;
    frames.push_back(std::move(f));
  }
  return frames;
}

Frame read_frame(Store& store, std::int64_t run, std::uint64_t step) {
  Statement s = store.prepare(
      "SELECT time, strain, box, lees_edwards_offset, final, N, x, y, vx, vy, omega "
      "FROM snapshots WHERE run = ? AND step = ?");
  s.bind(1, run).bind(2, as_int(step));
  if (!s.step())
    throw StoreError(store.path(), "run " + std::to_string(run) + " has no frame at step " +
                                       std::to_string(step));
  Frame f;
  f.step = step;
  f.time = s.column_double(0);
  f.strain = s.column_double(1);
  f.box = s.column_double(2);
  f.offset = s.column_double(3);
  f.final = s.column_int(4) != 0;
  const auto n = static_cast<std::size_t>(s.column_int(5));
  engine::Particles& p = f.particles;
  p.resize(n);
  p.x = from_blob(s.column_blob(6), n, store, "x");
  p.y = from_blob(s.column_blob(7), n, store, "y");
  p.vx = from_blob(s.column_blob(8), n, store, "vx");
  p.vy = from_blob(s.column_blob(9), n, store, "vy");
  p.omega = from_blob(s.column_blob(10), n, store, "omega");
  s = Statement();
  // The radii are the run's (the table particles), kept only when not all are a. A store of
  // version 8 or older (not migrated when opened read-only) has no such table: its disks are a.
  if (!store.has_table("particles")) return f;
  Statement radii =
      store.prepare("SELECT particle, radius FROM particles WHERE run = ? ORDER BY particle");
  radii.bind(1, run);
  std::vector<double> radius;
  bool sized = false;
  while (radii.step()) {
    radius.push_back(radii.column_double(1));
    sized = sized || radius.back() != engine::kRadius;
  }
  if (sized) {
    if (radius.size() != n)
      throw StoreError(store.path(), "run " + std::to_string(run) + " has " +
                                         std::to_string(radius.size()) + " radii for " +
                                         std::to_string(n) + " disks");
    p.radius = std::move(radius);
  }
  return f;
}

void discard_frames_after(Store& store, std::int64_t run, std::optional<std::uint64_t> step) {
  Statement s = store.prepare("DELETE FROM snapshots WHERE run = ? AND step > ?");
  s.bind(1, run).bind(2, step ? as_int(*step) : std::int64_t{-1});
  s.run();
}

}  // namespace spinshear::schema
