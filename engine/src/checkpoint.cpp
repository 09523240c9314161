#include "spinshear/engine/checkpoint.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <type_traits>

#include "spinshear/engine/contact_laws.hpp"

namespace spinshear::engine {

namespace {

constexpr char kMagic[8] = {'S', 'P', 'S', 'H', 'C', 'K', 'P', 'T'};
// 4: every field written by itself (no struct padding), each value checked on reading, the
// radii, the contacts' memory, each open collision's energy books, the measurement's drift
// series and the contact-value ladder, and a CRC-32C at the end.
// 3: the raw structs of 2 followed by the drift series and the ladder; 2: the engine's storage
// order (particles kept in cell order); 1 read as ids in order. All three are read (migrated)
// by read_raw_format below; from 1 and 2 the drift series and the ladder start empty (a window
// grown from them has no drift test and no ladder g0). Change the layout only with a new
// version: the test CheckpointLayout.ChangesOnlyWithTheFormatVersion compares its fingerprint.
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

namespace {

[[noreturn]] void corrupt(const std::string& what) {
  throw CheckpointError("checkpoint is corrupt: " + what);
}

// The three archives walk one list of fields (transfer_all): a Writer appends each value's
// bytes, a Reader reads and checks them, a Layout writes down each field's name and type.
class Writer {
 public:
  template <class T>
  void scalar(const char*, const T& value) {
    static_assert(std::is_arithmetic_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void flag(const char* name, const bool& value) {
    scalar(name, static_cast<std::uint8_t>(value ? 1 : 0));
  }
  template <class T>
  void vector(const char* name, const std::vector<T>& values) {
    static_assert(std::is_arithmetic_v<T>);
    scalar(name, static_cast<std::uint64_t>(values.size()));
    const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes.insert(bytes.end(), p, p + values.size() * sizeof(T));
  }
  template <class T, class F>
  void records(const char* name, const std::vector<T>& values, F&& each) {
    scalar(name, static_cast<std::uint64_t>(values.size()));
    for (const T& value : values) each(*this, value);
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, std::size_t base = 0,
         std::vector<CheckpointField>* fields = nullptr)
      : data_(data), size_(size), base_(base), fields_(fields) {}
  template <class T>
  void scalar(const char* name, T& value) {
    static_assert(std::is_arithmetic_v<T>);
    if (size_ - offset_ < sizeof(T)) corrupt(std::string("it ends inside ") + name);
    std::memcpy(&value, data_ + offset_, sizeof(T));
    note(name, sizeof(T));
    offset_ += sizeof(T);
  }
  void flag(const char* name, bool& value) {
    std::uint8_t byte = 0;
    scalar(name, byte);
    if (byte > 1) corrupt(std::string(name) + " is " + std::to_string(byte) + ", not 0 or 1");
    value = byte == 1;
  }
  template <class T>
  void vector(const char* name, std::vector<T>& values) {
    const std::uint64_t count = count_of(name);
    if (count > (size_ - offset_) / sizeof(T))
      corrupt(std::string(name) + " claims " + std::to_string(count) +
              " values, more than the bytes left");
    values.resize(count);
    if (count > 0) std::memcpy(values.data(), data_ + offset_, count * sizeof(T));
    note(name, count * sizeof(T));
    offset_ += count * sizeof(T);
  }
  template <class T, class F>
  void records(const char* name, std::vector<T>& values, F&& each) {
    const std::uint64_t count = count_of(name);
    if (count > size_ - offset_)  // every record takes at least a byte
      corrupt(std::string(name) + " claims " + std::to_string(count) + " records");
    values.resize(count);
    for (T& value : values) each(*this, value);
  }
  bool at_end() const { return offset_ == size_; }

 private:
  void note(const std::string& name, std::size_t bytes) {
    if (fields_ != nullptr) fields_->push_back({name, base_ + offset_, bytes});
  }
  // The count before a vector's values or a list of records, noted as "<name>.count".
  std::uint64_t count_of(const char* name) {
    std::uint64_t count = 0;
    if (size_ - offset_ < sizeof count) corrupt(std::string("it ends inside ") + name);
    std::memcpy(&count, data_ + offset_, sizeof count);
    note(std::string(name) + ".count", sizeof count);
    offset_ += sizeof count;
    return count;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t base_;
  std::vector<CheckpointField>* fields_;
  std::size_t offset_ = 0;
};

class Layout {
 public:
  template <class T>
  void scalar(const char* name, const T&) {
    text += std::string(name) + ":" + type<T>() + ";";
  }
  void flag(const char* name, const bool&) { text += std::string(name) + ":u8 flag;"; }
  template <class T>
  void vector(const char* name, const std::vector<T>&) {
    text += std::string(name) + ":u64 count, " + type<T>() + "[count];";
  }
  template <class T, class F>
  void records(const char* name, const std::vector<T>&, F&& each) {
    text += std::string(name) + ":u64 count, {";
    T one{};
    each(*this, one);
    text += "}[count];";
  }
  std::string text;

 private:
  template <class T>
  static std::string type() {
    const std::string kind = std::is_floating_point_v<T> ? "f" : (std::is_signed_v<T> ? "i" : "u");
    return kind + std::to_string(8 * sizeof(T));
  }
};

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

template <class Archive, class Kinematics>
void transfer_kinematics(Archive& a, Kinematics& k) {
  a.scalar("kx", k.kx);
  a.scalar("ky", k.ky);
  a.scalar("xi_n", k.xi_n);
  a.scalar("xi_t", k.xi_t);
}

template <class Archive, class Collision>
void transfer_collision(Archive& a, Collision& c) {
  a.scalar("i", c.i);
  a.scalar("j", c.j);
  a.scalar("first_step", c.first_step);
  transfer_kinematics(a, c.pre);
  a.scalar("max_overlap", c.max_overlap);
  a.scalar("interference", c.interference);
  a.flag("ignored", c.ignored);
  a.scalar("friction_work", c.friction_work);
  a.scalar("normal_work", c.normal_work);
}

template <class Archive, class Blocking>
void transfer_blocking(Archive& a, const char* name, Blocking& levels) {
  a.records(name, levels, [](auto& archive, auto& level) {
    archive.scalar("sum", level.sum);
    archive.scalar("sum_sq", level.sum_sq);
    archive.scalar("count", level.count);
    archive.scalar("pending", level.pending);
    archive.flag("has_pending", level.has_pending);
  });
}

template <class Archive, class Pending>
void transfer_pending(Archive& a, Pending& p) {
  a.scalar("sum", p.sum);
  a.scalar("count", p.count);
  a.scalar("block_length", p.block_length);
}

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

Drift drift_of(const DriftSeries& series) {
  return {series.block_sums(), series.pending()};
}

Series series_of(const MeasurementState& m, const ContactValueState& c) {
  Series out;
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    out.levels[k] = m.blocking[k].levels();
    out.drift[k] = drift_of(m.drift[k]);
  }
  out.g0 = m.g0_blocking.levels();
  out.g0_drift = drift_of(m.g0_drift);
  out.ladder_counts = c.counts;
  for (std::size_t k = 0; k < kRungs; ++k) {
    out.ladder_levels[k] = c.blocking[k].levels();
    out.ladder_drift[k] = drift_of(c.drift[k]);
  }
  out.ladder_evaluations = c.evaluations;
  return out;
}

template <class Archive>
void transfer_drift(Archive& a, const char* name, Drift& d) {
  a.vector(name, d.block_sums);
  transfer_pending(a, d.pending);
}

// The one list of what a checkpoint holds, in order, for writing, reading and its layout.
template <class Archive>
void transfer_all(Archive& a, EngineState& s, Series& series, MeasurementState& m) {
  a.scalar("step", s.step);
  const char* const field_names[] = {"x", "y", "vx", "vy", "omega", "fx", "fy", "torque", "radius"};
  for (std::size_t k = 0; k < Particles::kFields.size(); ++k)
    a.vector(field_names[k], s.particles.*Particles::kFields[k]);
  a.vector("pair_first", s.pair_first);
  a.vector("pair_second", s.pair_second);
  a.vector("peculiar_dx", s.peculiar_dx);
  a.vector("peculiar_dy", s.peculiar_dy);
  a.scalar("max_peculiar_sq", s.max_peculiar_sq);
  a.scalar("list_build_step", s.list_build_step);
  a.scalar("list_builds", s.list_builds);
  a.vector("storage_ids", s.storage_ids);
  a.vector("history_pairs", s.history.pairs);
  a.vector("history_values", s.history.values);
  a.flag("tracking", s.tracking);
  a.vector("pair_slot", s.pair_slot);
  a.records("open_collisions", s.open_collisions,
            [](auto& archive, auto& c) { transfer_collision(archive, c); });
  a.vector("free_slots", s.free_slots);
  std::uint64_t observables = kObservableCount;
  a.scalar("observables", observables);
  if (observables != kObservableCount)
    corrupt("it has " + std::to_string(observables) + " observables, this build " +
            std::to_string(kObservableCount));
  for (std::size_t k = 0; k < kObservableCount; ++k)
    transfer_blocking(a, std::string(name(static_cast<Observable>(k))).c_str(), series.levels[k]);
  transfer_blocking(a, "g0", series.g0);
  a.vector("gr_counts", m.gr_counts);
  a.scalar("gr_samples", m.gr_samples);
  a.scalar("samples", m.samples);
  a.scalar("max_overlap", m.max_overlap);
  a.vector("profile_vx", m.profile_vx);
  a.vector("profile_omega", m.profile_omega);
  a.vector("profile_count", m.profile_count);
  a.vector("profile_area", m.profile_area);
  for (std::size_t k = 0; k < kObservableCount; ++k)
    transfer_drift(a, "drift_block_sums", series.drift[k]);
  transfer_drift(a, "g0_drift_block_sums", series.g0_drift);
  a.vector("ladder_counts", series.ladder_counts);
  for (Levels& levels : series.ladder_levels) transfer_blocking(a, "ladder_g0", levels);
  for (Drift& drift : series.ladder_drift) transfer_drift(a, "ladder_drift_block_sums", drift);
  a.scalar("ladder_evaluations", series.ladder_evaluations);
}

bool finite(const std::vector<double>& values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

// Every value read is checked before anything is restored: a flipped bit that the CRC missed
// (or a blob of formats 1 to 3, which have none) is refused by name, not simulated.
void validate(const EngineState& s, const Series& series, const MeasurementState& m,
              const Simulation& simulation) {
  const auto& levels = series.levels;
  const Levels& g0 = series.g0;
  const std::size_t n = simulation.size();
  const double length = simulation.box().length();
  bool fields_finite = true;
  s.particles.for_each_field([&](const std::vector<double>& v) { fields_finite &= finite(v); });
  if (!fields_finite) corrupt("a particle field holds a value that is not finite");
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (!(s.particles.x[i] >= 0.0 && s.particles.x[i] < length && s.particles.y[i] >= 0.0 &&
          s.particles.y[i] < length))
      corrupt("disk " + std::to_string(i) + " lies outside the box");
  if (!finite(s.peculiar_dx) || !finite(s.peculiar_dy) || !std::isfinite(s.max_peculiar_sq) ||
      s.max_peculiar_sq < 0.0)
    corrupt("the list's displacements are not finite");
  if (s.list_build_step > s.step) corrupt("the list was built after the checkpoint's step");
  if (!finite(s.history.values)) corrupt("the contacts' memory is not finite");
  for (const OpenCollision& c : s.open_collisions)
    if (!(c.i < c.j && c.j < n && c.first_step <= s.step && std::isfinite(c.max_overlap) &&
          c.max_overlap >= 0.0 && std::isfinite(c.friction_work) && std::isfinite(c.normal_work)))
      corrupt("an open collision is out of range");
  for (std::int32_t slot : s.free_slots)
    if (slot < 0 || static_cast<std::size_t>(slot) >= s.open_collisions.size())
      corrupt("a free collision slot is out of range");
  for (std::int32_t slot : s.pair_slot)
    if (slot < -1) corrupt("a collision slot is out of range");
  auto check_levels = [](const Levels& l, const std::string& what) {
    for (const OnlineBlocking::Level& level : l)
      if (!std::isfinite(level.sum) || !std::isfinite(level.sum_sq) ||
          !std::isfinite(level.pending) || level.sum_sq < 0.0)
        corrupt("the blocking sums of " + what + " are not finite");
  };
  for (std::size_t k = 0; k < kObservableCount; ++k) {
    const std::string observable(name(static_cast<Observable>(k)));
    check_levels(levels[k], observable);
    const std::uint64_t count = levels[k].empty() ? 0 : levels[k][0].count;
    if (count != m.samples)
      corrupt(observable + " has " + std::to_string(count) + " samples, the window " +
              std::to_string(m.samples));
  }
  check_levels(g0, "g0");
  if ((g0.empty() ? 0 : g0[0].count) != m.gr_samples || m.gr_samples > m.samples)
    corrupt("the g(r) samples do not add up");
  if (!std::isfinite(m.max_overlap) || m.max_overlap < 0.0 || !finite(m.profile_vx) ||
      !finite(m.profile_omega) || !finite(m.profile_count) || !finite(m.profile_area))
    corrupt("the measurement's sums are not finite");
  // A drift series holds at most the window's samples (fewer when the window began from a
  // checkpoint without them), in fewer than 2 kBlocks blocks of a power-of-two length.
  auto check_drift = [](const Drift& d, std::uint64_t most, const std::string& what) {
    const DriftSeries::Pending& p = d.pending;
    if (!finite(d.block_sums) || !std::isfinite(p.sum) || p.block_length == 0 ||
        (p.block_length & (p.block_length - 1)) != 0 || p.count >= p.block_length ||
        d.block_sums.size() >= 2 * DriftSeries::kBlocks ||
        d.block_sums.size() * p.block_length + p.count > most)
      corrupt("the drift series of " + what + " does not fit its window");
  };
  for (std::size_t k = 0; k < kObservableCount; ++k)
    check_drift(series.drift[k], m.samples, std::string(name(static_cast<Observable>(k))));
  check_drift(series.g0_drift, m.gr_samples, "g0_fit");
  if (series.ladder_evaluations > m.gr_samples)
    corrupt("the contact ladder has more evaluations than the window's g(r) samples");
  for (std::size_t k = 0; k < kRungs; ++k) {
    const std::string rung = "the contact ladder's rung " + std::to_string(k);
    check_levels(series.ladder_levels[k], rung);
    const Levels& l = series.ladder_levels[k];
    if ((l.empty() ? 0 : l[0].count) > series.ladder_evaluations)
      corrupt(rung + " has more values than the ladder's evaluations");
    check_drift(series.ladder_drift[k], series.ladder_evaluations, rung);
  }
}

// Formats 1 to 3: the same fields with the structs as raw bytes (their padding included) and
// 31 observables, 3 with the drift series and the ladder after them; read and migrated to the
// current state. Their scenes had no later parameter.
void read_raw_format(Reader& r, std::uint32_t version, EngineState& s, Series& series,
                     MeasurementState& m) {
  constexpr std::size_t kFormat2Observables = 31;
  if (kObservableCount != kFormat2Observables)
    throw CheckpointError("checkpoint format " + std::to_string(version) + " holds " +
                          std::to_string(kFormat2Observables) + " observables, this build has " +
                          std::to_string(kObservableCount) + ": the run cannot resume from it");
  auto raw_levels = [&r](const char* name, Levels& out) {
    std::uint64_t count = 0;
    r.scalar(name, count);
    if (count > 64) corrupt(std::string(name) + " claims " + std::to_string(count) + " levels");
    out.resize(count);
    for (OnlineBlocking::Level& level : out) {  // 40 bytes: 4 × 8, a bool, 7 of padding
      r.scalar("sum", level.sum);
      r.scalar("sum_sq", level.sum_sq);
      r.scalar("count", level.count);
      r.scalar("pending", level.pending);
      r.flag("has_pending", level.has_pending);
      std::uint8_t padding[7];
      for (std::uint8_t& byte : padding) r.scalar("padding", byte);
    }
  };
  r.scalar("step", s.step);
  for (std::size_t k = 0; k + 1 < Particles::kFields.size(); ++k)  // no radius
    r.vector("particles", s.particles.*Particles::kFields[k]);
  r.vector("pair_first", s.pair_first);
  r.vector("pair_second", s.pair_second);
  r.vector("peculiar_dx", s.peculiar_dx);
  r.vector("peculiar_dy", s.peculiar_dy);
  r.scalar("max_peculiar_sq", s.max_peculiar_sq);
  r.scalar("list_build_step", s.list_build_step);
  r.scalar("list_builds", s.list_builds);
  if (version >= 2) r.vector("storage_ids", s.storage_ids);
  r.flag("tracking", s.tracking);
  r.vector("pair_slot", s.pair_slot);
  std::uint64_t open = 0;
  r.scalar("open_collisions", open);
  if (open > 1u << 30) corrupt("open_collisions claims " + std::to_string(open));
  s.open_collisions.resize(open);
  for (OpenCollision& c : s.open_collisions) {  // 64 bytes: the fields and 3 of padding
    r.scalar("i", c.i);
    r.scalar("j", c.j);
    r.scalar("first_step", c.first_step);
    transfer_kinematics(r, c.pre);
    r.scalar("max_overlap", c.max_overlap);
    r.scalar("interference", c.interference);
    r.flag("ignored", c.ignored);
    std::uint8_t padding[3];
    for (std::uint8_t& byte : padding) r.scalar("padding", byte);
  }
  r.vector("free_slots", s.free_slots);
  for (std::size_t k = 0; k < kObservableCount; ++k) raw_levels("blocking", series.levels[k]);
  raw_levels("g0", series.g0);
  r.vector("gr_counts", m.gr_counts);
  r.scalar("gr_samples", m.gr_samples);
  r.scalar("samples", m.samples);
  r.scalar("max_overlap", m.max_overlap);
  r.vector("profile_vx", m.profile_vx);
  r.vector("profile_omega", m.profile_omega);
  r.vector("profile_count", m.profile_count);
  if (version < 3) return;
  // The drift series and the ladder, each Pending as 24 bytes without padding.
  for (Drift& drift : series.drift) transfer_drift(r, "drift_block_sums", drift);
  transfer_drift(r, "g0_drift_block_sums", series.g0_drift);
  r.vector("ladder_counts", series.ladder_counts);
  for (Levels& levels : series.ladder_levels) raw_levels("ladder_g0", levels);
  for (Drift& drift : series.ladder_drift) transfer_drift(r, "ladder_drift_block_sums", drift);
  r.scalar("ladder_evaluations", series.ladder_evaluations);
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
