#include "spinshear/engine/checkpoint.hpp"

#include <cstring>
#include <string>
#include <type_traits>

namespace spinshear::engine {

namespace {

constexpr char kMagic[8] = {'S', 'P', 'S', 'H', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kFormatVersion = 1;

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
    if (size > (bytes_.size() - offset_) / sizeof(T)) throw CheckpointError("checkpoint is truncated or corrupt");
    values.resize(size);
    std::memcpy(values.data(), bytes_.data() + offset_, size * sizeof(T));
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
  return {s.nu, s.mu, s.gamma_dot, s.tau, s.box, s.dt, static_cast<double>(s.seed),
          s.friction == FrictionRule::capped ? 0.0 : 1.0, s.effective_velocity_noise(),
          static_cast<double>(s.particle_count())};
}

void put_blocking(Writer& w, const OnlineBlocking& b) { w.put(b.levels()); }
void get_blocking(Reader& r, OnlineBlocking& b) { r.get(b.mutable_levels()); }

}  // namespace

std::vector<std::uint8_t> save_checkpoint(const Simulation& simulation, const Measurement& measurement) {
  const EngineState s = simulation.save_state();
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put(kFormatVersion);
  w.put(scene_fingerprint(simulation.scene()));
  w.put(s.step);
  for (const auto* field : {&s.particles.x, &s.particles.y, &s.particles.vx, &s.particles.vy,
                            &s.particles.omega, &s.particles.fx, &s.particles.fy, &s.particles.torque})
    w.put(*field);
  w.put(s.pair_first);
  w.put(s.pair_second);
  w.put(s.peculiar_dx);
  w.put(s.peculiar_dy);
  w.put(s.max_peculiar_sq);
  w.put(s.list_build_step);
  w.put(s.list_builds);
  w.put(static_cast<std::uint8_t>(s.tracking));
  w.put(s.pair_slot);
  w.put(s.open_collisions);
  w.put(s.free_slots);
  for (const auto& b : measurement.blocking) put_blocking(w, b);
  put_blocking(w, measurement.g0_blocking);
  w.put(measurement.gr_counts_);
  w.put(measurement.gr_samples_);
  w.put(measurement.samples_);
  w.put(measurement.max_overlap_);
  w.put(measurement.profile_vx_);
  w.put(measurement.profile_omega_);
  w.put(measurement.profile_count_);
  return std::move(w.bytes);
}

void restore_checkpoint(const std::vector<std::uint8_t>& bytes, Simulation& simulation,
                        Measurement& measurement, CollisionSink* sink) {
  Reader r(bytes);
  char magic[8];
  for (char& c : magic) r.get(c);
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) throw CheckpointError("not a spinshear checkpoint");
  std::uint32_t version = 0;
  r.get(version);
  if (version != kFormatVersion)
    throw CheckpointError("checkpoint format " + std::to_string(version) + " is not supported (this build reads " +
                          std::to_string(kFormatVersion) + ")");
  std::vector<double> fingerprint;
  r.get(fingerprint);
  const std::vector<double> expected = scene_fingerprint(simulation.scene());
  if (fingerprint.size() != expected.size() ||
      std::memcmp(fingerprint.data(), expected.data(), expected.size() * sizeof(double)) != 0)
    throw CheckpointError("checkpoint belongs to another scene");

  EngineState s;
  r.get(s.step);
  for (auto* field : {&s.particles.x, &s.particles.y, &s.particles.vx, &s.particles.vy,
                      &s.particles.omega, &s.particles.fx, &s.particles.fy, &s.particles.torque})
    r.get(*field);
  r.get(s.pair_first);
  r.get(s.pair_second);
  r.get(s.peculiar_dx);
  r.get(s.peculiar_dy);
  r.get(s.max_peculiar_sq);
  r.get(s.list_build_step);
  r.get(s.list_builds);
  std::uint8_t tracking = 0;
  r.get(tracking);
  s.tracking = tracking != 0;
  r.get(s.pair_slot);
  r.get(s.open_collisions);
  r.get(s.free_slots);

  Measurement m = measurement;
  for (auto& b : m.blocking) get_blocking(r, b);
  get_blocking(r, m.g0_blocking);
  r.get(m.gr_counts_);
  r.get(m.gr_samples_);
  r.get(m.samples_);
  r.get(m.max_overlap_);
  r.get(m.profile_vx_);
  r.get(m.profile_omega_);
  r.get(m.profile_count_);
  if (!r.at_end()) throw CheckpointError("checkpoint has trailing bytes");
  if (m.gr_counts_.size() != measurement.gr_counts_.size() ||
      m.profile_vx_.size() != measurement.profile_vx_.size())
    throw CheckpointError("checkpoint was written with other measurement options");
  try {
    simulation.restore_state(s, s.tracking ? sink : nullptr);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(std::string("checkpoint does not fit this simulation: ") + e.what());
  }
  measurement = std::move(m);
}

}  // namespace spinshear::engine
