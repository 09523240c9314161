#include "spinshear/engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "effects.hpp"
#include "force_loop.hpp"
#include "integrator.hpp"
#include "thread_team.hpp"

namespace spinshear::engine {

namespace integrator {
void throw_non_finite(std::uint64_t step, double dt) {
  std::ostringstream message;
  message << "the run became unstable at step " << step
          << ": a non-finite position or velocity appeared (dt = " << dt
          << " t_col; use a smaller dt)";
  throw InstabilityError(message.str());
}
}  // namespace integrator

struct Simulation::ThreadedForces {
  explicit ThreadedForces(unsigned threads) : team(threads) {}
  ThreadTeam team;
  forces::PairPartition partition;
  std::vector<std::size_t> touching_counts;
  std::vector<std::uint8_t> finite;
  std::vector<double> max_sq;
};

Simulation::Simulation(const Scene& scene, const NumericalOptions& options)
    : scene_(scene), effects_(effects_of(scene)), options_(options) {
  check_options();
  placement_ = place_disks(scene_, particles_);
  assign_velocities(scene_, particles_);
  start();
}

Simulation::Simulation(const Scene& scene, const Particles& initial,
                       const NumericalOptions& options)
    : scene_(scene), effects_(effects_of(scene)), options_(options) {
  check_options();
  if (initial.size() != scene_.particle_count())
    throw SceneError("initial", "the initial state has " + std::to_string(initial.size()) +
                                    " disks, the scene's N is " +
                                    std::to_string(scene_.particle_count()));
  particles_ = initial;
  const std::size_t n = initial.size();
  for (const auto* field : {&particles_.y, &particles_.vx, &particles_.vy, &particles_.omega})
    if (field->size() != n)
      throw SceneError("initial", "the initial state's fields differ in length");
  for (auto* field : {&particles_.fx, &particles_.fy, &particles_.torque}) field->assign(n, 0.0);
  start();
}

void Simulation::check_options() const {
  validate(scene_);
  if (options_.threads < 1) throw std::invalid_argument("threads must be >= 1, got 0");
}

// What both constructors do once the particles exist (in id order): the vector path, the
// threads, the box, and the first list, which sorts the particles into cell order.
void Simulation::start() {
  options_.vector = resolve_vector_path(options_.vector);
  scratch_ = std::make_shared<forces::PairScratch>();
  scratch_->path = options_.vector;
  box_ = LeesEdwardsBox(scene_.box, scene_.gamma_dot, scene_.dt);
  set_threads(options_.threads);
  id_.resize(particles_.size());
  std::iota(id_.begin(), id_.end(), 0u);
  list_ = NeighbourList(kContactDistance, options_.skin);
  select_kernels();
  rebuild_list();
  sums_ = evaluate_forces_now();
}

bool vector_path_available(VectorPath path) {
#if defined(__x86_64__)
  // The wide paths are compiled for the x86-64-v3 and -v4 levels (AVX2 with FMA, BMI2, ...;
  // AVX-512 F, BW, CD, DQ, VL).
  if (path == VectorPath::avx2) return __builtin_cpu_supports("x86-64-v3");
  if (path == VectorPath::avx512) return __builtin_cpu_supports("x86-64-v4");
#endif
  return path == VectorPath::automatic || path == VectorPath::baseline;
}

const char* vector_path_name(VectorPath path) {
  switch (path) {
    case VectorPath::automatic:
      return "automatic";
    case VectorPath::baseline:
      return "baseline";
    case VectorPath::avx2:
      return "avx2";
    case VectorPath::avx512:
      return "avx512";
  }
  return "unknown";
}

VectorPath resolve_vector_path(VectorPath path) {
  if (path == VectorPath::automatic) {
    if (const char* forced = std::getenv("SPINSHEAR_VECTOR"); forced != nullptr && *forced) {
      const std::string value = forced;
      path = value == "baseline" ? VectorPath::baseline
             : value == "avx2"   ? VectorPath::avx2
             : value == "avx512" ? VectorPath::avx512
                                 : VectorPath::automatic;
      if (path == VectorPath::automatic)
        throw std::invalid_argument("SPINSHEAR_VECTOR=" + value +
                                    ": allowed values are baseline, avx2 and avx512");
    } else {
      for (VectorPath widest : {VectorPath::avx512, VectorPath::avx2})
        if (vector_path_available(widest)) return widest;
      return VectorPath::baseline;
    }
  }
  if (!vector_path_available(path))
    throw std::invalid_argument(std::string("vector path ") + vector_path_name(path) +
                                " (SPINSHEAR_VECTOR) is not available on this CPU");
  return path;
}

void Simulation::set_threads(unsigned threads) {
  if (threads < 1) throw std::invalid_argument("threads must be >= 1, got 0");
  options_.threads = threads;
  const auto team = static_cast<unsigned>(
      std::min<std::size_t>(threads, options_.useful_threads(particles_.size())));
  if (team > 1 && (threaded_ == nullptr || threaded_->team.size() != team))
    threaded_ = std::make_shared<ThreadedForces>(team);
  if (team <= 1) threaded_.reset();
  partition_stale_ = true;
}

// The kernels of one combination of effects: the plain step, the measuring step, and the
// measuring force evaluation without a step (diagnostics).
template <class Normal, class Tangential, class Torque, class Boundary, class Tracking>
void Simulation::install_kernels() {
  using Law = ContactLaw<Normal, Tangential>;
  plain_step_ = &Simulation::step_impl<Law, Torque, Boundary, Tracking, false>;
  measured_step_ = &Simulation::step_impl<Law, Torque, Boundary, Tracking, true>;
  measured_forces_ = &Simulation::evaluate_forces<Law, Boundary, effects::Untracked, true>;
}

void Simulation::select_kernels() {
  using namespace effects;
  const Selection selection{scene_, tracker_.active()};
  auto install = [this]<class... Effects>() { this->install_kernels<Effects...>(); };
  dispatch(selection, install, NormalLaws{}, TangentialLaws{}, BodyTorques{}, Boundaries{},
           Tracking{});
}

void Simulation::advance(std::uint64_t steps) {
  by_id_stale_ = true;
  for (std::uint64_t s = 0; s < steps; ++s) (this->*plain_step_)();
}

const ContactSums& Simulation::advance_measured() {
  by_id_stale_ = true;
  (this->*measured_step_)();
  return sums_;
}

const Particles& Simulation::particles() const {
  if (by_id_stale_) {
    const std::size_t n = particles_.size();
    Particles& out = particles_by_id_;
    for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy,
                       &Particles::omega, &Particles::fx, &Particles::fy, &Particles::torque}) {
      const std::vector<double>& from = particles_.*field;
      std::vector<double>& to = out.*field;
      to.resize(n);
      for (std::size_t k = 0; k < n; ++k) to[id_[k]] = from[k];
    }
    by_id_stale_ = false;
  }
  return particles_by_id_;
}

// Without a step the work is taken at the velocities as they are now.
ContactSums Simulation::evaluate_forces_now() {
  by_id_stale_ = true;
  (this->*measured_forces_)();
  forces::add_work<true, true>(dissipating_, particles_, sums_);
  return sums_;
}

template <class Law, class Torque, class Boundary, class Tracking, bool Measure>
void Simulation::step_impl() {
  if constexpr (!Measure) {
    if (threaded_ != nullptr) {
      threaded_step<Law, Torque, Boundary, Tracking>();
      return;
    }
  }
  const std::size_t n = particles_.size();
  const double next_offset = Boundary::sheared ? box_.offset(step_ + 1) : 0.0;
  const integrator::DriftResult drift = integrator::kick_drift<Law::friction, Torque, Boundary>(
      options_.vector, particles_, list_, box_, scene_.tau, 0, n, list_.max_peculiar_sq_);
  list_.max_peculiar_sq_ = drift.max_sq;
  if (drift.outside && !integrator::reenter<Boundary>(particles_, box_, next_offset, 0, n))
    integrator::throw_non_finite(step_ + 1, box_.dt());
  ++step_;
  if (list_.needs_rebuild(box_, step_)) rebuild_list();
  evaluate_forces<Law, Boundary, Tracking, Measure>();
  integrator::kick<Law::friction, Torque>(options_.vector, particles_, 0.5 * box_.dt(), scene_.tau,
                                          0, n);
  if constexpr (Measure)
    forces::add_work<Law::friction, Law::NormalLaw::dissipative>(dissipating_, particles_, sums_);
}

template <class Law, class Boundary, class Tracking, bool Measure>
void Simulation::evaluate_forces() {
  const auto params = Law::params(scene_, box_.dt());
  const double delta = Boundary::sheared ? box_.offset(step_) : 0.0;
  if constexpr (Tracking::active) tracker_.begin_step(list_.pair_count());
  forces::TrackingObserver tracking{tracker_.touching_pairs(), tracker_.touching_overlaps()};
  dissipating_.clear();
  forces::MeasuringObserver<Law> measuring{params, {}, &dissipating_};
  if constexpr (Measure && Tracking::active)
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta, *scratch_, tracking,
                                      measuring);
  else if constexpr (Measure)
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta, *scratch_, measuring);
  else if constexpr (Tracking::active)
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta, *scratch_, tracking);
  else
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta, *scratch_);
  if constexpr (Tracking::active)
    tracker_.end_step(tracking.count, list_, particles_, id_, box_, step_);
  if constexpr (Measure) sums_ = measuring.sums;
}

// The plain step on several threads (thread_team.hpp): the kicks, the drift and the
// re-entries over the particle ranges of the pair partition, the pair loop over the same
// ranges (force_loop.hpp), the list rebuild and the collision events in order on one thread.
// Bitwise the serial step.
template <class Law, class Torque, class Boundary, class Tracking>
void Simulation::threaded_step() {
  ThreadedForces& t = *threaded_;
  ThreadTeam& team = t.team;
  forces::PairPartition& part = t.partition;
  const std::size_t n = particles_.size();
  const std::size_t ranges = team.size();
  if (partition_stale_) {
    part.build(list_, n, ranges);
    partition_stale_ = false;
  }
  const double tau = scene_.tau;
  const double next_offset = Boundary::sheared ? box_.offset(step_ + 1) : 0.0;
  t.finite.assign(ranges, 1);
  t.max_sq.assign(ranges, list_.max_peculiar_sq_);
  team.run([&](std::size_t range) {
    const std::size_t begin = part.particle_begin[range], end = part.particle_begin[range + 1];
    const integrator::DriftResult drift = integrator::kick_drift<Law::friction, Torque, Boundary>(
        options_.vector, particles_, list_, box_, tau, begin, end, t.max_sq[range]);
    t.max_sq[range] = drift.max_sq;
    if (drift.outside)
      t.finite[range] = integrator::reenter<Boundary>(particles_, box_, next_offset, begin, end);
  });
  if (std::find(t.finite.begin(), t.finite.end(), 0) != t.finite.end())
    integrator::throw_non_finite(step_ + 1, box_.dt());
  list_.max_peculiar_sq_ = *std::max_element(t.max_sq.begin(), t.max_sq.end());
  ++step_;
  if (list_.needs_rebuild(box_, step_)) rebuild_list();
  if (partition_stale_) {
    part.build(list_, n, ranges);
    partition_stale_ = false;
  }

  const auto params = Law::params(scene_, box_.dt());
  const double delta = Boundary::sheared ? box_.offset(step_) : 0.0;
  const std::size_t pairs = list_.pair_count();
  if constexpr (Tracking::active) tracker_.begin_step(pairs);
  std::uint32_t* const touching = Tracking::active ? tracker_.touching_pairs() : nullptr;
  double* const overlaps = Tracking::active ? tracker_.touching_overlaps() : nullptr;
  t.touching_counts.assign(ranges, 0);
  scratch_->reserve(pairs);
  team.run([&](std::size_t range) {
    forces::evaluate_crossing<Law, Boundary>(params, particles_, list_, box_, delta, part, range);
    team.barrier();
    const std::size_t first_pair = part.pair_begin[range];
    t.touching_counts[range] = forces::accumulate_range<Law, Boundary, Tracking::active>(
        params, particles_, list_, box_, delta, part, range, *scratch_,
        Tracking::active ? touching + first_pair : nullptr,
        Tracking::active ? overlaps + first_pair : nullptr);
    // Untracked, a range's forces are complete here: its particles take the last kick at once.
    if constexpr (!Tracking::active)
      integrator::kick<Law::friction, Torque>(options_.vector, particles_, 0.5 * box_.dt(), tau,
                                              part.particle_begin[range],
                                              part.particle_begin[range + 1]);
  });
  if constexpr (Tracking::active) {
    // The touching pairs of each range, joined in range order: ascending, as the serial loop.
    std::size_t count = 0;
    for (std::size_t range = 0; range < ranges; ++range) {
      const std::size_t begin = part.pair_begin[range], found = t.touching_counts[range];
      std::copy(touching + begin, touching + begin + found, touching + count);
      std::copy(overlaps + begin, overlaps + begin + found, overlaps + count);
      count += found;
    }
    tracker_.end_step(count, list_, particles_, id_, box_, step_);
    team.run([&](std::size_t range) {
      integrator::kick<Law::friction, Torque>(options_.vector, particles_, 0.5 * box_.dt(), tau,
                                              part.particle_begin[range],
                                              part.particle_begin[range + 1]);
    });
  }
}

// The storage is re-sorted into cell order at every rebuild (the collision tracker keeps its
// state by particle id, so nothing needs to follow the storage but the id map).
void Simulation::rebuild_list() {
  partition_stale_ = true;
  by_id_stale_ = true;
  if (options_.cell_order) sort_into_cell_order();
  if (!tracker_.active()) {
    list_.build(particles_, box_, box_.offset(step_), step_);
    return;
  }
  const auto open = tracker_.open_by_pair();
  list_.build(particles_, box_, box_.offset(step_), step_);
  tracker_.carry_over(open, list_, id_);
}

void Simulation::sort_into_cell_order() {
  const std::vector<std::uint32_t> order = list_.cell_order(particles_, box_);
  const std::size_t n = order.size();
  std::vector<double> sorted(n);
  for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy,
                     &Particles::omega, &Particles::fx, &Particles::fy, &Particles::torque}) {
    std::vector<double>& values = particles_.*field;
    for (std::size_t k = 0; k < n; ++k) sorted[k] = values[order[k]];
    values.swap(sorted);
  }
  std::vector<std::uint32_t> ids(n);
  for (std::size_t k = 0; k < n; ++k) ids[k] = id_[order[k]];
  id_.swap(ids);
}

void Simulation::start_tracking(CollisionSink* sink) {
  tracker_.start(sink, list_, particles_, id_, box_, step_);
  effects_.track_collisions = true;
  select_kernels();
}

void Simulation::stop_tracking() {
  if (!tracker_.active()) return;
  tracker_.stop(step_);
  effects_.track_collisions = false;
  select_kernels();
}

double Simulation::kinetic_energy() const {
  const Particles& p = particles();
  double energy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    energy += 0.5 * kMass * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
    energy += 0.5 * kInertia * p.omega[i] * p.omega[i];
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
  const Particles& p = particles();
  std::array<double, 2> total{0.0, 0.0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    total[0] += kMass * p.vx[i];
    total[1] += kMass * p.vy[i];
  }
  return total;
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t total =
      bytes(id_) + bytes(dissipating_) + list_.memory_bytes() + tracker_.memory_bytes();
  for (const Particles* p : {&particles_, static_cast<const Particles*>(&particles_by_id_)})
    for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy,
                       &Particles::omega, &Particles::fx, &Particles::fy, &Particles::torque})
      total += bytes(p->*field);
  if (threaded_ != nullptr) {
    const forces::PairPartition& part = threaded_->partition;
    total += bytes(part.crossing_pair) + bytes(part.incoming_particle) + bytes(part.incoming_slot) +
             bytes(part.touching) +
             4 * bytes(part.fx);  // fx, fy, torque, overlap per crossing slot
  }
  return total;
}

EngineState Simulation::save_state() const {
  EngineState state;
  state.tracking = tracker_.active();
  if (state.tracking) {
    state.pair_slot = tracker_.pair_slot();
    state.open_collisions = tracker_.open_collisions();
    state.free_slots = tracker_.free_slots();
  }
  const std::size_t n = particles_.size();
  state.step = step_;
  state.particles = particles();
  state.pair_first.resize(list_.pair_count());
  state.pair_second.resize(list_.pair_count());
  for (std::size_t p = 0; p < list_.pair_count(); ++p) {
    state.pair_first[p] = id_[list_.first[p]];
    state.pair_second[p] = id_[list_.second[p]];
  }
  state.peculiar_dx.resize(n);
  state.peculiar_dy.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    state.peculiar_dx[id_[k]] = list_.peculiar_dx[k];
    state.peculiar_dy[id_[k]] = list_.peculiar_dy[k];
  }
  state.storage_ids = id_;
  state.max_peculiar_sq = list_.max_peculiar_sq_;
  state.list_build_step = list_.build_step_;
  state.list_builds = list_.builds_;
  return state;
}

void Simulation::restore_state(const EngineState& state, CollisionSink* sink) {
  if (state.tracking && sink == nullptr)
    throw std::invalid_argument(
        "engine state was saved while tracking collisions: a collision sink is needed");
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
  std::vector<std::uint32_t> ids = state.storage_ids;
  if (ids.empty()) {
    ids.resize(n);
    std::iota(ids.begin(), ids.end(), 0u);
  }
  std::vector<std::uint32_t> storage_index(n, static_cast<std::uint32_t>(n));
  if (ids.size() != n)
    throw std::invalid_argument("engine state has a storage order of the wrong size");
  for (std::size_t k = 0; k < n; ++k) {
    if (ids[k] >= n || storage_index[ids[k]] != n)
      throw std::invalid_argument("engine state has a storage order that is not a permutation");
    storage_index[ids[k]] = static_cast<std::uint32_t>(k);
  }
  step_ = state.step;
  id_ = std::move(ids);
  for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy,
                     &Particles::omega, &Particles::fx, &Particles::fy, &Particles::torque}) {
    std::vector<double>& to = particles_.*field;
    const std::vector<double>& from = state.particles.*field;
    for (std::size_t k = 0; k < n; ++k) to[k] = from[id_[k]];
  }
  list_.first.resize(state.pair_first.size());
  list_.second.resize(state.pair_second.size());
  for (std::size_t p = 0; p < state.pair_first.size(); ++p) {
    list_.first[p] = storage_index[state.pair_first[p]];
    list_.second[p] = storage_index[state.pair_second[p]];
  }
  list_.peculiar_dx.resize(n);
  list_.peculiar_dy.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    list_.peculiar_dx[k] = state.peculiar_dx[id_[k]];
    list_.peculiar_dy[k] = state.peculiar_dy[id_[k]];
  }
  list_.max_peculiar_sq_ = state.max_peculiar_sq;
  list_.build_step_ = state.list_build_step;
  list_.builds_ = state.list_builds;
  partition_stale_ = true;
  by_id_stale_ = true;
  effects_.track_collisions = state.tracking;
  tracker_.restore(state.tracking ? sink : nullptr, state.pair_slot, state.open_collisions,
                   state.free_slots, list_, id_, step_);
  select_kernels();
}

void Simulation::set_particles(const Particles& particles) {
  if (particles.size() != particles_.size())
    throw std::invalid_argument("set_particles: particle count differs from the scene's N");
  particles_ = particles;
  std::iota(id_.begin(), id_.end(), 0u);
  rebuild_list();
  sums_ = evaluate_forces_now();
}

}  // namespace spinshear::engine
