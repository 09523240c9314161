#include "spinshear/engine/checkpoint.hpp"

#include <cstring>
#include <string>
#include <type_traits>

namespace spinshear::engine {

namespace {

constexpr char kMagic[8] = {'S', 'P', 'S', 'H', 'C', 'K', 'P', 'T'};
// 2: the engine's storage order (particles kept in cell order). 1 is read as ids in order.
// 3: the measurement's drift series and the contact-value ladder (read from 1 and 2 as empty:
// a window grown from such a checkpoint has no drift test and no ladder g0).
constexpr std::uint32_t kFormatVersion = 3;

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  template <class T>
  void put(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<std::uint64_t>(values.size()));
    const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes.insert(bytes.end(), p, p + values.size() * sizeof(T));
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  explicit Reader(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  template <class T>
  void get(T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
  }
  template <class T>
  void get(std::vector<T>& values) {
    std::uint64_t size = 0;
    get(size);
    if (size > (bytes_.size() - offset_) / sizeof(T))
      throw CheckpointError("checkpoint is truncated or corrupt");
    values.resize(size);
    if (size > 0) std::memcpy(values.data(), bytes_.data() + offset_, size * sizeof(T));
    offset_ += size * sizeof(T);
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (bytes_.size() - offset_ < n) throw CheckpointError("checkpoint is truncated or corrupt");
  }
  const std::vector<std::uint8_t>& bytes_;
  std::size_t offset_ = 0;
};

// The scene parameters that a checkpoint must match, bit for bit.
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
  // e joins only when it is not 1, so that the checkpoints already stored stay readable.
  if (s.restitution != 1.0) fingerprint.push_back(s.restitution);
  return fingerprint;
}

void transfer(Writer& w, const auto& value) {
  w.put(value);
}
void transfer(Reader& r, auto& value) {
  r.get(value);
}

// The one list of what a checkpoint holds, in order, for writing and for reading alike.
template <class Archive, class State, class Meas>
void transfer_all(Archive& archive, State& s, Meas& m, std::uint32_t version) {
  transfer(archive, s.step);
  for (auto* field : {&s.particles.x, &s.particles.y, &s.particles.vx, &s.particles.vy,
                      &s.particles.omega, &s.particles.fx, &s.particles.fy, &s.particles.torque})
    transfer(archive, *field);
  transfer(archive, s.pair_first);
  transfer(archive, s.pair_second);
  transfer(archive, s.peculiar_dx);
  transfer(archive, s.peculiar_dy);
  transfer(archive, s.max_peculiar_sq);
  transfer(archive, s.list_build_step);
  transfer(archive, s.list_builds);
  if (version >= 2) transfer(archive, s.storage_ids);
  transfer(archive, s.tracking);
  transfer(archive, s.pair_slot);
  transfer(archive, s.open_collisions);
  transfer(archive, s.free_slots);
  for (auto& blocking : m.blocking) transfer(archive, blocking.levels_);
  transfer(archive, m.g0_blocking.levels_);
  transfer(archive, m.gr_counts_);
  transfer(archive, m.gr_samples_);
  transfer(archive, m.samples_);
  transfer(archive, m.max_overlap_);
  transfer(archive, m.profile_vx_);
  transfer(archive, m.profile_omega_);
  transfer(archive, m.profile_count_);
  if (version >= 3) {
    auto drift = [&archive](auto& series) {
      transfer(archive, series.block_sums_);
      transfer(archive, series.pending_);
    };
    for (auto& series : m.drift) drift(series);
    drift(m.g0_drift);
    transfer(archive, m.contact.counts_);
    for (auto& blocking : m.contact.blocking_) transfer(archive, blocking.levels_);
    for (auto& series : m.contact.drift_) drift(series);
    transfer(archive, m.contact.evaluations_);
  }
}

}  // namespace

std::vector<std::uint8_t> save_checkpoint(const Simulation& simulation,
                                          const Measurement& measurement) {
  const EngineState state = simulation.save_state();
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put(kFormatVersion);
  w.put(scene_fingerprint(simulation.scene()));
  transfer_all(w, state, measurement, kFormatVersion);
  return std::move(w.bytes);
}

void restore_checkpoint(const std::vector<std::uint8_t>& bytes, Simulation& simulation,
                        Measurement& measurement, CollisionSink* sink) {
  Reader r(bytes);
  char magic[8];
  for (char& c : magic) r.get(c);
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw CheckpointError("not a spinshear checkpoint");
  std::uint32_t version = 0;
  r.get(version);
  if (version < 1 || version > kFormatVersion)
    throw CheckpointError("checkpoint format " + std::to_string(version) +
                          " is not supported (this build reads 1 to " +
                          std::to_string(kFormatVersion) + ")");
  std::vector<double> fingerprint;
  r.get(fingerprint);
  const std::vector<double> expected = scene_fingerprint(simulation.scene());
  if (fingerprint.size() != expected.size() ||
      std::memcmp(fingerprint.data(), expected.data(), expected.size() * sizeof(double)) != 0)
    throw CheckpointError("checkpoint belongs to another scene");

  EngineState state;
  Measurement restored = measurement;
  transfer_all(r, state, restored, version);
  if (!r.at_end()) throw CheckpointError("checkpoint has trailing bytes");
  if (restored.gr_counts_.size() != measurement.gr_counts_.size() ||
      restored.profile_vx_.size() != measurement.profile_vx_.size() ||
      restored.contact.counts_.size() != measurement.contact.counts_.size())
    throw CheckpointError("checkpoint was written with other measurement options");
  try {
    simulation.restore_state(state, state.tracking ? sink : nullptr);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(std::string("checkpoint does not fit this simulation: ") + e.what());
  }
  measurement = std::move(restored);
}

}  // namespace spinshear::engine
