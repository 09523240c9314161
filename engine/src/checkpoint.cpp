#include "spinshear/engine/checkpoint.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <type_traits>

#include "checkpoint_state.hpp"
#include "spinshear/engine/contact_laws.hpp"

namespace spinshear::engine {

namespace {

constexpr char kMagic[8] = {'S', 'P', 'S', 'H', 'C', 'K', 'P', 'T'};
// 4: every field written by itself (no struct padding), each value checked on reading, the
// radii, the contacts' memory, each open collision's energy books, the measurement's drift
// series and the contact-value ladder, and a CRC-32C at the end.
// 3: the raw structs of 2 followed by the drift series and the ladder; 2: the engine's storage
// order (particles kept in cell order); 1 read as ids in order. All three are read (migrated)
// by read_raw_format (checkpoint_legacy.cpp); from 1 and 2 the drift series and the ladder start
// empty (a window grown from them has no drift test and no ladder g0). Change the layout only with
// a new version: the test CheckpointLayout.ChangesOnlyWithTheFormatVersion compares its
// fingerprint.
constexpr std::uint32_t kFormatVersion = 4;

}  // namespace

// CRC-32C (Castagnoli), reflected, table-driven.
std::uint32_t crc32c(const std::uint8_t* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0x82F63B78u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t k = 0; k < size; ++k) crc = table[(crc ^ data[k]) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

using namespace checkpoint_io;

namespace {

// The scene parameters that a checkpoint must match, bit for bit. A parameter added after
// checkpoints were stored joins only when it is not at its default, so that they stay readable.
std::vector<double> scene_fingerprint(const Scene& s) {
  std::vector<double> fingerprint = {s.nu,
                                     s.mu,
                                     s.gamma_dot,
                                     s.tau,
                                     s.box,
                                     s.dt,
                                     static_cast<double>(s.seed),
                                     s.friction == FrictionRule::capped ? 0.0 : 1.0,
                                     s.effective_velocity_noise(),
                                     static_cast<double>(s.particle_count())};
  if (s.restitution != 1.0) fingerprint.push_back(s.restitution);
  // A law by its place in its list (hooke 0, hertz 1; coulomb 0, spring 1), so that a third law
  // gets a fingerprint of its own; the seed's laws add nothing.
  auto index_of = [](std::span<const LawDescription> laws, const std::string& name) {
    const LawDescription* law = find_law(laws, name);
    if (law == nullptr) throw CheckpointError("the scene's contact law '" + name + "' is unknown");
    return static_cast<double>(law - laws.data());
  };
  if (s.normal != "hooke")
    fingerprint.insert(fingerprint.end(), {-1.0, index_of(normal_laws(), s.normal)});
  if (s.tangential != "coulomb")
    fingerprint.insert(fingerprint.end(),
                       {-2.0, index_of(tangential_laws(), s.tangential), s.tangential_stiffness});
  if (!s.sizes.monodisperse()) {
    fingerprint.insert(fingerprint.end(), {-3.0, static_cast<double>(s.sizes.kind)});
    switch (s.sizes.kind) {
      case SizeKind::bidisperse:
        fingerprint.insert(fingerprint.end(), {s.sizes.ratio, s.sizes.fraction});
        break;
      case SizeKind::uniform:
        fingerprint.insert(fingerprint.end(), {s.sizes.min, s.sizes.max});
        break;
      case SizeKind::lognormal:
        fingerprint.push_back(s.sizes.sigma);
        break;
      case SizeKind::monodisperse:
      case SizeKind::given:  // the radii themselves are in the particles
        break;
    }
  }
  return fingerprint;
}

}  // namespace

std::uint32_t checkpoint_format_version() {
  return kFormatVersion;
}

std::string checkpoint_layout() {
  Layout layout;
  EngineState state;
  Series series;
  MeasurementState m;
  transfer_all(layout, state, series, m);
  return layout.text;
}

std::vector<std::uint8_t> save_checkpoint(const Simulation& simulation,
                                          const Measurement& measurement) {
  EngineState state = simulation.save_state();
  MeasurementState m = measurement.state();
  Series series = series_of(m, measurement.contact().state());
  Writer w;
  for (char c : kMagic) w.scalar("magic", c);
  w.scalar("version", kFormatVersion);
  w.vector("scene", scene_fingerprint(simulation.scene()));
  transfer_all(w, state, series, m);
  w.scalar("crc32c", crc32c(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

namespace {
// The format of a checkpoint's bytes, after its magic and, from format 4 on, its CRC are
// checked; `size` becomes the length before the CRC.
std::uint32_t checked_version(const std::vector<std::uint8_t>& bytes, std::size_t& size) {
  if (bytes.size() < sizeof kMagic + sizeof(std::uint32_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError("not a spinshear checkpoint");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + sizeof kMagic, sizeof version);
  if (version < 1 || version > kFormatVersion)
    throw CheckpointError("checkpoint format " + std::to_string(version) +
                          " is not supported (this build reads formats 1 to " +
                          std::to_string(kFormatVersion) + ")");
  size = bytes.size();
  if (version >= 4) {
    if (size < sizeof kMagic + 2 * sizeof(std::uint32_t)) corrupt("it is truncated");
    std::uint32_t stored = 0;
    size -= sizeof stored;
    std::memcpy(&stored, bytes.data() + size, sizeof stored);
    if (stored != crc32c(bytes.data(), size))
      corrupt("its CRC-32C does not match (a changed or truncated blob)");
  }
  return version;
}
}  // namespace

std::vector<CheckpointField> checkpoint_fields(const std::vector<std::uint8_t>& bytes) {
  std::size_t size = 0;
  if (checked_version(bytes, size) != kFormatVersion)
    throw CheckpointError("checkpoint_fields reads the current format only");
  std::vector<CheckpointField> fields;
  const std::size_t base = sizeof kMagic + sizeof kFormatVersion;
  Reader r(bytes.data() + base, size - base, base, &fields);
  std::vector<double> fingerprint;
  r.vector("scene", fingerprint);
  EngineState state;
  Series series;
  MeasurementState m;
  transfer_all(r, state, series, m);
  return fields;
}

void restore_checkpoint(const std::vector<std::uint8_t>& bytes, Simulation& simulation,
                        Measurement& measurement, CollisionSink* sink) {
  std::size_t size = 0;
  const std::uint32_t version = checked_version(bytes, size);
  Reader r(bytes.data() + sizeof kMagic + sizeof version, size - sizeof kMagic - sizeof version);
  std::vector<double> fingerprint;
  r.vector("scene", fingerprint);
  const std::vector<double> expected = scene_fingerprint(simulation.scene());
  if (fingerprint.size() != expected.size() ||
      std::memcmp(fingerprint.data(), expected.data(), expected.size() * sizeof(double)) != 0)
    throw CheckpointError("checkpoint belongs to another scene");

  EngineState state;
  Series series;
  MeasurementState m;
  if (version >= 4)
    transfer_all(r, state, series, m);
  else
    read_raw_format(r, version, state, series, m);
  if (!r.at_end()) corrupt("it has trailing bytes");
  if (version < 4) m.profile_area.clear();  // the seed's disks: no areas kept
  // Formats 1 and 2 had no drift series and no ladder: they start empty.
  if (version < 3) series.ladder_counts.assign(measurement.contact().counts().size(), 0);
  validate(state, series, m, simulation);
  auto drift_series = [](Drift& d) {
    return DriftSeries::from_blocks(std::move(d.block_sums), d.pending);
  };
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    m.blocking[k] = OnlineBlocking::from_levels(std::move(series.levels[k]));
    m.drift[k] = drift_series(series.drift[k]);
  }
  m.g0_blocking = OnlineBlocking::from_levels(std::move(series.g0));
  m.g0_drift = drift_series(series.g0_drift);
  ContactValueState contact;
  contact.counts = std::move(series.ladder_counts);
  for (std::size_t k = 0; k < kRungs; ++k) {
    contact.blocking[k] = OnlineBlocking::from_levels(std::move(series.ladder_levels[k]));
    contact.drift[k] = drift_series(series.ladder_drift[k]);
  }
  contact.evaluations = series.ladder_evaluations;
  Measurement restored = measurement;
  try {
    restored.restore(std::move(m), std::move(contact));
  } catch (const std::invalid_argument& e) {
    throw CheckpointError("checkpoint was written with other measurement options");
  }
  try {
    simulation.restore_state(state, state.tracking ? sink : nullptr);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(std::string("checkpoint does not fit this simulation: ") + e.what());
  }
  measurement = std::move(restored);
}

}  // namespace spinshear::engine
