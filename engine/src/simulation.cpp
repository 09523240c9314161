#include "spinshear/engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spinshear::engine {

namespace {

/// Compile-time effect set of a step: friction mode (0 off, 1 capped, 2 sign), body torque,
/// shear. Collision tracking and measurement are template flags of the kernels themselves.
template <int FrictionMode, bool Torque, bool Shear>
struct Kind {
  static constexpr bool friction = FrictionMode != 0;
  static constexpr bool capped = FrictionMode == 1;
  static constexpr bool torque = Torque;
  static constexpr bool shear = Shear;
};

constexpr double kContactDistance = 2.0 * kRadius;
// m* = m / (2 (1 + 1/K)): tangential effective mass of a pair (physics.md §2).
constexpr double kTangentialMass = kMass / (2.0 * (1.0 + 1.0 / kInertiaFactor));

inline double wrap_into(double v, double length) {
  if (v >= length) v -= length;
  else if (v < 0.0) v += length;
  if (v >= length || v < 0.0) {  // far outside (only after the −Δ shift): wrap exactly
    v -= length * std::floor(v / length);
    if (v >= length) v = 0.0;
  }
  return v;
}

inline std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) {
  return (static_cast<std::uint64_t>(i) << 32) | j;
}

}  // namespace

Simulation::Simulation(const Scene& scene, const NumericalOptions& options)
    : scene_(scene), effects_(effects_of(scene)), options_(options) {
  validate(scene_);
  box_ = LeesEdwardsBox(scene_.box, scene_.gamma_dot, scene_.dt);
  placement_ = place_disks(scene_, particles_);
  assign_velocities(scene_, particles_);
  list_ = NeighbourList(kContactDistance, options_.skin);
  select_kernels();
  rebuild_list();
  sums_ = evaluate_forces_now();
}

template <int FrictionMode, bool Torque, bool Shear>
void Simulation::install_kernels() {
  using K = Kind<FrictionMode, Torque, Shear>;
  if (sink_ != nullptr) {
    plain_step_ = &Simulation::step_impl<K, false, true>;
    measured_step_ = &Simulation::step_impl<K, true, true>;
  } else {
    plain_step_ = &Simulation::step_impl<K, false, false>;
    measured_step_ = &Simulation::step_impl<K, true, false>;
  }
  measured_forces_ = &Simulation::evaluate_forces<K, true, false>;
}

void Simulation::select_kernels() {
  const int friction = !effects_.friction ? 0 : scene_.friction == FrictionRule::capped ? 1 : 2;
  const int code = friction * 4 + (effects_.torque ? 2 : 0) + (effects_.shear ? 1 : 0);
  switch (code) {
    case 0: install_kernels<0, false, false>(); break;
    case 1: install_kernels<0, false, true>(); break;
    case 2: install_kernels<0, true, false>(); break;
    case 3: install_kernels<0, true, true>(); break;
    case 4: install_kernels<1, false, false>(); break;
    case 5: install_kernels<1, false, true>(); break;
    case 6: install_kernels<1, true, false>(); break;
    case 7: install_kernels<1, true, true>(); break;
    case 8: install_kernels<2, false, false>(); break;
    case 9: install_kernels<2, false, true>(); break;
    case 10: install_kernels<2, true, false>(); break;
    default: install_kernels<2, true, true>(); break;
  }
}

void Simulation::advance(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) (this->*plain_step_)();
}

const ContactSums& Simulation::advance_measured() {
  (this->*measured_step_)();
  return sums_;
}

ContactSums Simulation::evaluate_forces_now() {
  (this->*measured_forces_)();
  return sums_;
}

template <class K, bool Measure, bool Track>
void Simulation::step_impl() {
  kick_drift<K>();
  ++step_;
  if (list_.needs_rebuild(box_, step_)) rebuild_list();
  evaluate_forces<K, Measure, Track>();
  kick<K>();
}

// First half kick and drift of velocity Verlet (physics.md §5), fused with the peculiar
// displacement bookkeeping of the neighbour list and the Lees–Edwards re-entry (§3).
template <class K>
void Simulation::kick_drift() {
  const std::size_t n = particles_.size();
  const double dt = box_.dt(), half_dt = 0.5 * dt;
  const double length = box_.length(), half_length = 0.5 * length;
  const double gamma_dot = box_.gamma_dot();
  const double image_velocity = box_.image_velocity();
  const double next_offset = K::shear ? box_.offset(step_ + 1) : 0.0;
  const double tau = scene_.tau;
  double* __restrict x = particles_.x.data();
  double* __restrict y = particles_.y.data();
  double* __restrict vx = particles_.vx.data();
  double* __restrict vy = particles_.vy.data();
  double* __restrict omega = particles_.omega.data();
  const double* __restrict fx = particles_.fx.data();
  const double* __restrict fy = particles_.fy.data();
  const double* __restrict torque = particles_.torque.data();
  double* __restrict px = list_.peculiar_dx.data();
  double* __restrict py = list_.peculiar_dy.data();
  // Kick and drift in one branch-free loop that the compiler vectorises ...
  double max_sq = list_.max_peculiar_sq_;
#pragma omp simd reduction(max : max_sq)
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += fx[i] * (half_dt / kMass);
    vy[i] += fy[i] * (half_dt / kMass);
    if constexpr (K::friction) omega[i] += torque[i] * (half_dt / kInertia);
    if constexpr (K::torque) omega[i] -= tau * half_dt;  // body torque −I τ̃ ẑ (§4)
    if constexpr (K::shear) px[i] += (vx[i] - gamma_dot * (y[i] - half_length)) * dt;
    else px[i] += vx[i] * dt;
    py[i] += vy[i] * dt;
    x[i] += vx[i] * dt;
    y[i] += vy[i] * dt;
    const double p_sq = px[i] * px[i] + py[i] * py[i];
    max_sq = p_sq > max_sq ? p_sq : max_sq;
  }
  // ... and the rare re-entries through the boundaries in a second pass whose branches are
  // almost never taken: through y = L, y − L, x − Δ, c_x − γ̇L; through y = 0 the reverse.
  for (std::size_t i = 0; i < n; ++i) {
    if (y[i] >= length) [[unlikely]] {
      y[i] = wrap_into(y[i], length);
      if constexpr (K::shear) {
        x[i] -= next_offset;
        vx[i] -= image_velocity;
      }
    } else if (y[i] < 0.0) [[unlikely]] {
      y[i] = wrap_into(y[i], length);
      if constexpr (K::shear) {
        x[i] += next_offset;
        vx[i] += image_velocity;
      }
    }
    if (x[i] >= length || x[i] < 0.0) [[unlikely]] x[i] = wrap_into(x[i], length);
  }
  list_.max_peculiar_sq_ = max_sq;
}

template <class K>
void Simulation::kick() {
  const std::size_t n = particles_.size();
  const double half_dt = 0.5 * box_.dt();
  double* __restrict vx = particles_.vx.data();
  double* __restrict vy = particles_.vy.data();
  double* __restrict omega = particles_.omega.data();
  const double* __restrict fx = particles_.fx.data();
  const double* __restrict fy = particles_.fy.data();
  const double* __restrict torque = particles_.torque.data();
  const double tau = scene_.tau;
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += fx[i] * (half_dt / kMass);
    vy[i] += fy[i] * (half_dt / kMass);
    if constexpr (K::friction) omega[i] += torque[i] * (half_dt / kInertia);
    if constexpr (K::torque) omega[i] -= tau * half_dt;
  }
}

// The contact law of physics.md §2 over the Verlet list, each pair once (Newton's third law).
template <class K, bool Measure, bool Track>
void Simulation::evaluate_forces() {
  const std::size_t n = particles_.size();
  const double length = box_.length(), half_length = 0.5 * length, inverse_length = 1.0 / length;
  const double delta = K::shear ? box_.offset(step_) : 0.0;
  const double image_velocity = box_.image_velocity();
  const double mu = scene_.mu;
  const double cap_rate = kTangentialMass / box_.dt();  // m* / Δt
  const double* __restrict x = particles_.x.data();
  const double* __restrict y = particles_.y.data();
  const double* __restrict vx = particles_.vx.data();
  const double* __restrict vy = particles_.vy.data();
  const double* __restrict omega = particles_.omega.data();
  double* __restrict fx = particles_.fx.data();
  double* __restrict fy = particles_.fy.data();
  double* __restrict torque = particles_.torque.data();
  std::fill(fx, fx + n, 0.0);
  std::fill(fy, fy + n, 0.0);
  if constexpr (K::friction) std::fill(torque, torque + n, 0.0);

  ContactSums sums;
  // Track only: the loop notes the pairs in contact and their overlaps, two sequential stores
  // for about one pair in a hundred at ν = 0.7; the open collisions are looked up after it, in
  // a loop of independent loads, so that no cache miss stalls the force loop.
  if constexpr (Track) {
    touching_pairs_.resize(list_.pair_count());
    touching_overlaps_.resize(list_.pair_count());
  }
  std::uint32_t* __restrict touching = touching_pairs_.data();
  double* __restrict touching_overlap = touching_overlaps_.data();
  std::size_t touching_count = 0;
  const std::uint32_t* __restrict first = list_.first.data();
  const std::uint32_t* __restrict second = list_.second.data();
  const std::size_t pairs = list_.pair_count();
  for (std::size_t p = 0; p < pairs; ++p) {
    const std::uint32_t i = first[p], j = second[p];
    double dx = x[j] - x[i];
    double dy = y[j] - y[i];
    double image_dvx = 0.0;  // velocity of j's image relative to j, along x
    if (dy > half_length) {
      dy -= length;
      if constexpr (K::shear) {
        dx -= delta;
        image_dvx = -image_velocity;
      }
    } else if (dy < -half_length) {
      dy += length;
      if constexpr (K::shear) {
        dx += delta;
        image_dvx = image_velocity;
      }
    }
    dx -= length * std::rint(dx * inverse_length);
    const double distance_sq = dx * dx + dy * dy;
    if (distance_sq >= kContactDistance * kContactDistance) {
      continue;  // with tracking, an open collision not seen in contact below has ended
    }
    const double distance = std::sqrt(distance_sq);
    const double inverse_distance = 1.0 / distance;
    const double kx = dx * inverse_distance, ky = dy * inverse_distance;
    const double overlap = kContactDistance - distance;
    const double normal_force = kStiffness * overlap;  // Hooke, no damping: e = 1
    double force_x = normal_force * kx;                // on j; −force on i
    double force_y = normal_force * ky;
    double xi_t = 0.0, friction = 0.0;
    if constexpr (K::friction) {
      const double dvx = vx[j] - vx[i] + (K::shear ? image_dvx : 0.0), dvy = vy[j] - vy[i];
      // ξ_t = (c_i − c_j)·t + a (ω_i + ω_j), t = (−k_y, k_x)
      xi_t = (dvx * ky - dvy * kx) + kRadius * (omega[i] + omega[j]);
    }
    if constexpr (Track) {
      touching[touching_count] = static_cast<std::uint32_t>(p);
      touching_overlap[touching_count++] = overlap;
    }
    if constexpr (K::friction) {
      // Kinetic Coulomb friction f = sign(ξ_t) μ κ l; capped so that one step's impulse
      // cannot reverse ξ_t: |f| ≤ m* |ξ_t| / Δt (§2).
      const double limit = mu * normal_force;
      if constexpr (K::capped) {
        friction = std::copysign(std::min(limit, cap_rate * std::abs(xi_t)), xi_t);
      } else {
        friction = xi_t > 0.0 ? limit : (xi_t < 0.0 ? -limit : 0.0);
      }
      const double tx = -ky, ty = kx;
      force_x += friction * tx;
      force_y += friction * ty;
      const double contact_torque = -kRadius * friction;  // on both i and j
      torque[i] += contact_torque;
      torque[j] += contact_torque;
    }
    fx[j] += force_x;
    fy[j] += force_y;
    fx[i] -= force_x;
    fy[i] -= force_y;
    if constexpr (Measure) {
      // σ^(c)_ji A = Σ F_i^{i→j} (x^i − x^j)_j with x^i − x^j = −d (§6)
      sums.stress_sum[0][0] -= force_x * dx;
      sums.stress_sum[0][1] -= force_y * dx;
      sums.stress_sum[1][0] -= force_x * dy;
      sums.stress_sum[1][1] -= force_y * dy;
      sums.potential_energy += 0.5 * kStiffness * overlap * overlap;
      sums.max_overlap = std::max(sums.max_overlap, overlap);
      ++sums.contacts;
      if constexpr (K::friction) sums.friction_power_sum += std::abs(friction) * std::abs(xi_t);
    }
  }
  if constexpr (Track) {
    handle_collision_events(find_collision_events(touching_count));
    update_interference();
  }
  if constexpr (Measure) sums_ = sums;
}

void Simulation::rebuild_list() {
  if (sink_ == nullptr) {
    list_.build(particles_, box_, box_.offset(step_), step_);
    return;
  }
  // Carry the open collisions over to the new pair indices. Only pairs whose first particle
  // has a contact can hold one; those few are looked up among the open collisions.
  std::vector<std::pair<std::uint64_t, std::int32_t>> open;
  for (std::size_t slot = 0; slot < slots_.size(); ++slot)
    if (slot_pair_[slot] != kNoPair)
      open.emplace_back(pair_key(slots_[slot].i, slots_[slot].j), static_cast<std::int32_t>(slot));
  std::sort(open.begin(), open.end());
  list_.build(particles_, box_, box_.offset(step_), step_);
  pair_slot_.assign(list_.pair_count(), -1);
  std::size_t carried = 0;
  for (std::size_t p = 0; p < pair_slot_.size() && carried < open.size(); ++p) {
    if (contact_count_[list_.first[p]] == 0) continue;
    const std::uint64_t key = pair_key(list_.first[p], list_.second[p]);
    const auto it = std::lower_bound(open.begin(), open.end(), std::pair{key, std::int32_t{-1}});
    if (it == open.end() || it->first != key) continue;
    pair_slot_[p] = it->second;
    slot_pair_[static_cast<std::size_t>(it->second)] = static_cast<std::uint32_t>(p);
    ++carried;
  }
  // The list holds every pair closer than 2a + skin, so a touching pair cannot be dropped.
  if (carried != open.size())
    throw std::logic_error("neighbour-list rebuild lost an open collision");
}

std::int32_t Simulation::open_collision(const OpenCollision& collision, std::uint32_t pair) {
  std::int32_t slot;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
    slots_[static_cast<std::size_t>(slot)] = collision;
  } else {
    slot = static_cast<std::int32_t>(slots_.size());
    slots_.push_back(collision);
    slot_pair_.push_back(kNoPair);
    slot_seen_.push_back(0);
  }
  slot_pair_[static_cast<std::size_t>(slot)] = pair;
  slot_seen_[static_cast<std::size_t>(slot)] = step_;
  return slot;
}

// The collisions that begin or end at this step (§7), in pair order, from the pairs the force
// loop found touching: a touching pair without an open collision begins one; an open collision
// whose pair was not touching has reached its first step with l = 0 again, and ends.
std::size_t Simulation::find_collision_events(std::size_t touching_count) {
  collision_events_.resize(list_.pair_count());
  const std::uint64_t now = step_;
  std::size_t count = 0;
  for (std::size_t k = 0; k < touching_count; ++k) {
    const std::uint32_t pair = touching_pairs_[k];
    const std::int32_t slot = pair_slot_[pair];
    if (slot < 0) {
      collision_events_[count++] = pair;
    } else {
      slot_seen_[static_cast<std::size_t>(slot)] = now;
      double& deepest = slots_[static_cast<std::size_t>(slot)].max_overlap;
      deepest = std::max(deepest, touching_overlaps_[k]);
    }
  }
  const std::size_t begun = count;
  for (std::size_t slot = 0; slot < slots_.size(); ++slot)
    if (slot_pair_[slot] != kNoPair && slot_seen_[slot] != now) collision_events_[count++] = slot_pair_[slot];
  if (count > begun)
    std::sort(collision_events_.begin(), collision_events_.begin() + static_cast<std::ptrdiff_t>(count));
  return count;
}

void Simulation::close_collision(std::int32_t slot, const ContactKinematics& post, bool complete) {
  const OpenCollision& c = slots_[static_cast<std::size_t>(slot)];
  if (!c.ignored && sink_ != nullptr) {
    CollisionRecord record;
    record.i = c.i;
    record.j = c.j;
    record.first_step = c.first_step;
    record.last_step = complete ? step_ - 1 : step_;
    record.pre = c.pre;
    record.post = post;
    record.max_overlap = c.max_overlap;
    record.interference = c.interference;
    record.complete = complete;
    sink_->on_collision(record);
  }
  slot_pair_[static_cast<std::size_t>(slot)] = kNoPair;
  free_slots_.push_back(slot);
}

// Opens and closes the collisions found by the force loop, in pair order (§7). The kinematics
// are recomputed exactly as the loop computed them: positions and velocities are unchanged.
void Simulation::handle_collision_events(std::size_t count) {
  const double delta = box_.offset(step_);
  const Particles& p = particles_;
  for (std::size_t e = 0; e < count; ++e) {
    const std::uint32_t pair = collision_events_[e];
    const std::uint32_t i = list_.first[pair], j = list_.second[pair];
    const Separation s = box_.minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], delta);
    const double distance = std::sqrt(s.dx * s.dx + s.dy * s.dy);
    const double kx = s.dx / distance, ky = s.dy / distance;
    const double dvx = p.vx[j] - p.vx[i] + s.dvx, dvy = p.vy[j] - p.vy[i];
    const ContactKinematics kinematics{kx, ky, -(dvx * kx + dvy * ky),
                                       (dvx * ky - dvy * kx) + kRadius * (p.omega[i] + p.omega[j])};
    std::int32_t& slot = pair_slot_[pair];
    if (slot >= 0) {
      remove_contact(i, j);
      close_collision(slot, kinematics, true);
      slot = -1;
    } else {
      slot = open_collision({i, j, step_, kinematics, kContactDistance - distance, 0, false}, pair);
      add_contact(i, j, slot);
    }
  }
}

// The contacts of each particle, kept up to date at the opening and closing of collisions.
void Simulation::add_contact(std::uint32_t i, std::uint32_t j, std::int32_t slot) {
  for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
    std::uint8_t& count = contact_count_[a];
    if (count < kMaxContacts) {
      contact_partner_[a * kMaxContacts + count] = b;
      contact_slot_[a * kMaxContacts + count] = slot;
      ++count;
    }
    mark_changed(a);
  }
}

void Simulation::remove_contact(std::uint32_t i, std::uint32_t j) {
  for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
    std::uint8_t& count = contact_count_[a];
    for (std::uint32_t k = 0; k < count; ++k)
      if (contact_partner_[a * kMaxContacts + k] == b) {
        --count;
        contact_partner_[a * kMaxContacts + k] = contact_partner_[a * kMaxContacts + count];
        contact_slot_[a * kMaxContacts + k] = contact_slot_[a * kMaxContacts + count];
        break;
      }
    mark_changed(a);
  }
}

void Simulation::mark_changed(std::uint32_t particle) {
  if (!contacts_changed_[particle]) {
    contacts_changed_[particle] = 1;
    changed_particles_.push_back(particle);
  }
}

// n_int (§7): distinct other particles touching i or j at a step, |N(i) ∪ N(j)| − 2,
// maximised over the collision. It can only change at a step where a contact of i or j opened
// or closed, so only the contacts of the particles whose contacts changed are recounted.
void Simulation::update_interference() {
  for (std::uint32_t i : changed_particles_) {
    const std::uint32_t zi = contact_count_[i];
    for (std::uint32_t k = 0; k < zi; ++k) {
      const std::uint32_t j = contact_partner_[i * kMaxContacts + k];
      const std::uint32_t zj = contact_count_[j];
      std::uint32_t common = 0;
      for (std::uint32_t a = 0; a < zi; ++a)
        for (std::uint32_t b = 0; b < zj; ++b)
          common += contact_partner_[i * kMaxContacts + a] == contact_partner_[j * kMaxContacts + b];
      auto& open = slots_[static_cast<std::size_t>(contact_slot_[i * kMaxContacts + k])];
      open.interference = std::max(open.interference, (zi - 1) + (zj - 1) - common);
    }
    contacts_changed_[i] = 0;
  }
  changed_particles_.clear();
}

void Simulation::reset_contacts() {
  const std::size_t n = particles_.size();
  contact_count_.assign(n, 0);
  contact_partner_.assign(n * kMaxContacts, 0);
  contact_slot_.assign(n * kMaxContacts, -1);
  contacts_changed_.assign(n, 0);
  changed_particles_.clear();
}

void Simulation::start_tracking(CollisionSink* sink) {
  if (sink == nullptr) throw std::invalid_argument("start_tracking needs a collision sink");
  if (sink_ != nullptr) stop_tracking();
  sink_ = sink;
  effects_.track_collisions = true;
  reset_contacts();
  slots_.clear();
  slot_pair_.clear();
  slot_seen_.clear();
  free_slots_.clear();
  pair_slot_.assign(list_.pair_count(), -1);
  // Pairs touching now began before tracking: follow them to their end without a record.
  const double delta = box_.offset(step_);
  for (std::size_t p = 0; p < list_.pair_count(); ++p) {
    const std::uint32_t i = list_.first[p], j = list_.second[p];
    const Separation s = box_.minimum_image(particles_.x[j] - particles_.x[i],
                                            particles_.y[j] - particles_.y[i], delta);
    if (s.dx * s.dx + s.dy * s.dy < kContactDistance * kContactDistance) {
      pair_slot_[p] = open_collision({i, j, step_, {}, 0.0, 0, true}, static_cast<std::uint32_t>(p));
      add_contact(i, j, pair_slot_[p]);
    }
  }
  update_interference();
  select_kernels();
}

void Simulation::stop_tracking() {
  if (sink_ == nullptr) return;
  for (std::size_t p = 0; p < pair_slot_.size(); ++p)
    if (pair_slot_[p] >= 0) close_collision(pair_slot_[p], {}, false);
  pair_slot_.clear();
  slots_.clear();
  slot_pair_.clear();
  slot_seen_.clear();
  free_slots_.clear();
  for (auto* field : {&contact_partner_, &changed_particles_}) field->clear();
  contact_count_.clear();
  contact_slot_.clear();
  contacts_changed_.clear();
  sink_ = nullptr;
  effects_.track_collisions = false;
  select_kernels();
}

double Simulation::kinetic_energy() const {
  double energy = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    energy += 0.5 * kMass * (particles_.vx[i] * particles_.vx[i] + particles_.vy[i] * particles_.vy[i]);
    energy += 0.5 * kInertia * particles_.omega[i] * particles_.omega[i];
  }
  return energy;
}

double Simulation::potential_energy() const {
  double energy = 0.0;
  const double delta = box_.offset(step_);
  for (std::size_t p = 0; p < list_.pair_count(); ++p) {
    const std::uint32_t i = list_.first[p], j = list_.second[p];
    const Separation s = box_.minimum_image(particles_.x[j] - particles_.x[i],
                                            particles_.y[j] - particles_.y[i], delta);
    const double overlap = kContactDistance - std::sqrt(s.dx * s.dx + s.dy * s.dy);
    if (overlap > 0.0) energy += 0.5 * kStiffness * overlap * overlap;
  }
  return energy;
}

std::array<double, 2> Simulation::momentum() const {
  std::array<double, 2> total{0.0, 0.0};
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    total[0] += kMass * particles_.vx[i];
    total[1] += kMass * particles_.vy[i];
  }
  return total;
}

EngineState Simulation::save_state() const {
  EngineState state;
  state.tracking = sink_ != nullptr;
  if (state.tracking) {
    state.pair_slot = pair_slot_;
    state.open_collisions = slots_;
    state.free_slots = free_slots_;
  }
  state.step = step_;
  state.particles = particles_;
  state.pair_first = list_.first;
  state.pair_second = list_.second;
  state.peculiar_dx = list_.peculiar_dx;
  state.peculiar_dy = list_.peculiar_dy;
  state.max_peculiar_sq = list_.max_peculiar_sq_;
  state.list_build_step = list_.build_step_;
  state.list_builds = list_.builds_;
  return state;
}

void Simulation::restore_state(const EngineState& state, CollisionSink* sink) {
  if (state.tracking && sink == nullptr)
    throw std::invalid_argument("engine state was saved while tracking collisions: a collision sink is needed");
  if (state.tracking && state.pair_slot.size() != state.pair_first.size())
    throw std::invalid_argument("engine state has a collision slot table of the wrong size");
  for (std::int32_t slot : state.pair_slot)
    if (slot >= static_cast<std::int32_t>(state.open_collisions.size()))
      throw std::invalid_argument("engine state has a collision slot out of range");
  const std::size_t n = particles_.size();
  if (state.particles.size() != n || state.peculiar_dx.size() != n ||
      state.pair_first.size() != state.pair_second.size())
    throw std::invalid_argument("engine state does not belong to this scene (particle count " +
                                std::to_string(state.particles.size()) + ", expected " +
                                std::to_string(n) + ")");
  for (std::size_t p = 0; p < state.pair_first.size(); ++p)
    if (state.pair_first[p] >= n || state.pair_second[p] >= n)
      throw std::invalid_argument("engine state has a pair index out of range");
  step_ = state.step;
  particles_ = state.particles;
  list_.first = state.pair_first;
  list_.second = state.pair_second;
  list_.peculiar_dx = state.peculiar_dx;
  list_.peculiar_dy = state.peculiar_dy;
  list_.max_peculiar_sq_ = state.max_peculiar_sq;
  list_.build_step_ = state.list_build_step;
  list_.builds_ = state.list_builds;
  sink_ = state.tracking ? sink : nullptr;
  effects_.track_collisions = state.tracking;
  pair_slot_ = state.pair_slot;
  slots_ = state.open_collisions;
  free_slots_ = state.free_slots;
  slot_pair_.assign(slots_.size(), kNoPair);
  slot_seen_.assign(slots_.size(), step_);
  for (std::size_t p = 0; p < pair_slot_.size(); ++p)
    if (pair_slot_[p] >= 0) slot_pair_[static_cast<std::size_t>(pair_slot_[p])] = static_cast<std::uint32_t>(p);
  if (state.tracking) {
    // The contacts are exactly the open collisions: rebuild them (n_int is order-free).
    reset_contacts();
    for (std::size_t p = 0; p < pair_slot_.size(); ++p)
      if (pair_slot_[p] >= 0) add_contact(list_.first[p], list_.second[p], pair_slot_[p]);
    for (std::uint32_t particle : changed_particles_) contacts_changed_[particle] = 0;
    changed_particles_.clear();
  }
  select_kernels();
}

void Simulation::set_particles(const Particles& particles) {
  if (particles.size() != particles_.size())
    throw std::invalid_argument("set_particles: particle count differs from the scene's N");
  particles_ = particles;
  rebuild_list();
  sums_ = evaluate_forces_now();
}

}  // namespace spinshear::engine
