#include "spinshear/engine/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "effects.hpp"
#include "force_loop.hpp"
#include "integrator.hpp"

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
  forces::PairForces pairs;
  std::vector<std::uint32_t> start;
  std::vector<std::uint64_t> incidence;
  std::vector<std::size_t> touching_counts;
};

namespace {
std::pair<std::size_t, std::size_t> chunk(std::size_t n, int part, int parts) {
  const auto p = static_cast<std::size_t>(part), q = static_cast<std::size_t>(parts);
  return {n * p / q, n * (p + 1) / q};
}
}  // namespace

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

void Simulation::start() {
  if (options_.threads > 1) threaded_ = std::make_shared<ThreadedForces>();
  box_ = LeesEdwardsBox(scene_.box, scene_.gamma_dot, scene_.dt);
  list_ = NeighbourList(kContactDistance, options_.skin);
  select_kernels();
  rebuild_list();
  sums_ = evaluate_forces_now();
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
  for (std::uint64_t s = 0; s < steps; ++s) (this->*plain_step_)();
}

const ContactSums& Simulation::advance_measured() {
  (this->*measured_step_)();
  return sums_;
}

// Without a step the work is taken at the velocities as they are now.
ContactSums Simulation::evaluate_forces_now() {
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
  list_.max_peculiar_sq_ = integrator::kick_drift<Law::friction, Torque, Boundary>(
      particles_, list_, box_, scene_.tau, 0, n, list_.max_peculiar_sq_);
  integrator::reenter<Boundary>(particles_, box_, next_offset, step_ + 1, 0, n);
  ++step_;
  if (list_.needs_rebuild(box_, step_)) rebuild_list();
  evaluate_forces<Law, Boundary, Tracking, Measure>();
  integrator::kick<Law::friction, Torque>(particles_, 0.5 * box_.dt(), scene_.tau, 0, n);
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
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta, tracking, measuring);
  else if constexpr (Measure)
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta, measuring);
  else if constexpr (Tracking::active)
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta, tracking);
  else
    forces::accumulate<Law, Boundary>(params, particles_, list_, box_, delta);
  if constexpr (Tracking::active) tracker_.end_step(tracking.count, list_, particles_, box_, step_);
  if constexpr (Measure) sums_ = measuring.sums;
}

// Each particle's pairs in ascending pair order, 2 p + 1 where it is second, 2 p where first.
void Simulation::build_incidence() {
  ThreadedForces& t = *threaded_;
  const std::size_t n = particles_.size(), pairs = list_.pair_count();
  t.start.assign(n + 1, 0);
  for (std::size_t p = 0; p < pairs; ++p) {
    ++t.start[list_.first[p] + 1];
    ++t.start[list_.second[p] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) t.start[i + 1] += t.start[i];
  t.incidence.resize(2 * pairs);
  std::vector<std::uint32_t> fill(t.start.begin(), t.start.end() - 1);
  for (std::size_t p = 0; p < pairs; ++p) {
    t.incidence[fill[list_.first[p]]++] = 2 * static_cast<std::uint64_t>(p);
    t.incidence[fill[list_.second[p]]++] = 2 * static_cast<std::uint64_t>(p) + 1;
  }
  t.pairs.fx.resize(pairs);
  t.pairs.fy.resize(pairs);
  t.pairs.torque.resize(pairs);
  t.pairs.touching.resize(pairs);
  incidence_stale_ = false;
}

// The plain step on several threads (OpenMP): the kicks and the drift over particle chunks,
// the pair loop in two passes (force_loop.hpp), the rare re-entries and the collision events
// in order on one thread. Bitwise the serial step.
template <class Law, class Torque, class Boundary, class Tracking>
void Simulation::threaded_step() {
  const std::size_t n = particles_.size();
  const int threads = static_cast<int>(options_.threads);
  const double tau = scene_.tau;
  const double next_offset = Boundary::sheared ? box_.offset(step_ + 1) : 0.0;
  double max_sq = list_.max_peculiar_sq_;
#pragma omp parallel num_threads(threads) reduction(max : max_sq)
  {
    const auto [begin, end] = chunk(n, omp_get_thread_num(), omp_get_num_threads());
    max_sq = integrator::kick_drift<Law::friction, Torque, Boundary>(particles_, list_, box_, tau,
                                                                     begin, end, max_sq);
  }
  list_.max_peculiar_sq_ = max_sq;
  integrator::reenter<Boundary>(particles_, box_, next_offset, step_ + 1, 0, n);
  ++step_;
  if (list_.needs_rebuild(box_, step_)) rebuild_list();
  if (incidence_stale_) build_incidence();

  ThreadedForces& t = *threaded_;
  const auto params = Law::params(scene_, box_.dt());
  const double delta = Boundary::sheared ? box_.offset(step_) : 0.0;
  const std::size_t pairs = list_.pair_count();
  if constexpr (Tracking::active) tracker_.begin_step(pairs);
  std::uint32_t* const touching = Tracking::active ? tracker_.touching_pairs() : nullptr;
  double* const overlaps = Tracking::active ? tracker_.touching_overlaps() : nullptr;
  t.touching_counts.assign(static_cast<std::size_t>(threads), 0);
#pragma omp parallel num_threads(threads)
  {
    const int part = omp_get_thread_num(), parts = omp_get_num_threads();
    const auto [begin, end] = chunk(pairs, part, parts);
    t.touching_counts[static_cast<std::size_t>(part)] =
        forces::evaluate_pairs<Law, Boundary, Tracking::active>(
            params, particles_, list_, box_, delta, t.pairs, begin, end,
            Tracking::active ? touching + begin : nullptr,
            Tracking::active ? overlaps + begin : nullptr);
#pragma omp barrier
    const auto [first, last] = chunk(n, part, parts);
    forces::gather<Law>(t.pairs, t.start, t.incidence, particles_, first, last);
  }
  if constexpr (Tracking::active) {
    // The touching pairs of each chunk, joined in chunk order: ascending, as the serial loop.
    std::size_t count = 0;
    for (int part = 0; part < threads; ++part) {
      const std::size_t begin = chunk(pairs, part, threads).first,
                        found = t.touching_counts[static_cast<std::size_t>(part)];
      std::copy(touching + begin, touching + begin + found, touching + count);
      std::copy(overlaps + begin, overlaps + begin + found, overlaps + count);
      count += found;
    }
    tracker_.end_step(count, list_, particles_, box_, step_);
  }
#pragma omp parallel num_threads(threads)
  {
    const auto [begin, end] = chunk(n, omp_get_thread_num(), omp_get_num_threads());
    integrator::kick<Law::friction, Torque>(particles_, 0.5 * box_.dt(), tau, begin, end);
  }
}

void Simulation::rebuild_list() {
  incidence_stale_ = true;
  if (!tracker_.active()) {
    list_.build(particles_, box_, box_.offset(step_), step_);
    return;
  }
  const auto open = tracker_.open_by_pair();
  list_.build(particles_, box_, box_.offset(step_), step_);
  tracker_.carry_over(open, list_);
}

void Simulation::start_tracking(CollisionSink* sink) {
  tracker_.start(sink, list_, particles_, box_, step_);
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
  double energy = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    energy +=
        0.5 * kMass * (particles_.vx[i] * particles_.vx[i] + particles_.vy[i] * particles_.vy[i]);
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
  state.tracking = tracker_.active();
  if (state.tracking) {
    state.pair_slot = tracker_.pair_slot();
    state.open_collisions = tracker_.open_collisions();
    state.free_slots = tracker_.free_slots();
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
  step_ = state.step;
  particles_ = state.particles;
  list_.first = state.pair_first;
  list_.second = state.pair_second;
  list_.peculiar_dx = state.peculiar_dx;
  list_.peculiar_dy = state.peculiar_dy;
  list_.max_peculiar_sq_ = state.max_peculiar_sq;
  list_.build_step_ = state.list_build_step;
  list_.builds_ = state.list_builds;
  incidence_stale_ = true;
  effects_.track_collisions = state.tracking;
  tracker_.restore(state.tracking ? sink : nullptr, state.pair_slot, state.open_collisions,
                   state.free_slots, list_, n, step_);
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
