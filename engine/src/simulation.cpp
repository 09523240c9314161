#include "spinshear/engine/simulation.hpp"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <stdexcept>
#include <string>

#include "effects.hpp"
#include "force_loop.hpp"
#include "integrator.hpp"
#include "threaded_forces.hpp"

namespace spinshear::engine {

// The kernels of each normal law and size policy are compiled in their own files
// (kernels_*.cpp, kernels.hpp).
extern template void Simulation::install_kernels_of<laws::Hooke, effects::SeedSizes>();
extern template void Simulation::install_kernels_of<laws::Hooke, effects::DiskSizes>();
extern template void Simulation::install_kernels_of<laws::DampedHooke, effects::SeedSizes>();
extern template void Simulation::install_kernels_of<laws::DampedHooke, effects::DiskSizes>();
extern template void Simulation::install_kernels_of<laws::Hertz, effects::SeedSizes>();
extern template void Simulation::install_kernels_of<laws::Hertz, effects::DiskSizes>();

namespace integrator {
void throw_non_finite(std::uint64_t step, double dt) {
  throw InstabilityError("the run became unstable at step " + std::to_string(step) +
                         ": a non-finite position or velocity appeared (dt = " +
                         ParameterSpec::number(dt, 6) + " t_col; use a smaller dt)");
}
}  // namespace integrator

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
  const std::vector<double> radii = disk_radii(scene_.sizes, n, scene_.seed);
  if (particles_.radius.empty()) particles_.radius = radii;
  if (particles_.radius != radii)
    throw SceneError("initial", "the initial state's radii are not the scene's sizes (" +
                                    to_string(scene_.sizes) + ")");
  for (auto* field : {&particles_.fx, &particles_.fy, &particles_.torque}) field->assign(n, 0.0);
  start();
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::check_options() const {
  validate(scene_);
  if (options_.threads < 1) throw std::invalid_argument("threads must be >= 1, got 0");
}

// What both constructors do once the particles exist (in id order): the vector path, the
// threads, the box, and the first list, which sorts the particles into cell order.
void Simulation::start() {
  options_.vector = resolve_vector_path(options_.vector);
  scratch_ = std::make_unique<forces::PairScratch>();
  scratch_->path = options_.vector;
  kick_factors_ = std::make_unique<sizes::KickFactors>();
  box_ = LeesEdwardsBox(scene_.box, scene_.gamma_dot, scene_.dt);
  set_threads(options_.threads);
  id_.resize(particles_.size());
  std::iota(id_.begin(), id_.end(), 0u);
  list_ = NeighbourList::for_contacts(particles_.max_radius(), options_.skin);
  update_sizes();
  select_kernels();
  rebuild_list();
  sums_ = evaluate_forces_now();
}

std::size_t usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int count = CPU_COUNT(&set);
    if (count > 0) return static_cast<std::size_t>(count);
  }
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  return online > 0 ? static_cast<std::size_t>(online) : 1;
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
    threaded_ = std::make_unique<ThreadedForces>(team);
  if (team <= 1) threaded_.reset();
  partition_stale_ = true;
}

void Simulation::select_kernels() {
  effects_.track_collisions = tracker_.active();
  auto install = [this]<class Normal, class Sizes>() { this->install_kernels_of<Normal, Sizes>(); };
  effects::dispatch(effects_, install, laws::Normal{}, effects::SizePolicies{});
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
    scatter(particles_, id_, particles_by_id_);
    by_id_stale_ = false;
  }
  return particles_by_id_;
}

sizes::View Simulation::size_view() const {
  if (particles_.radius.empty()) return {};
  return {particles_.radius.data(), kick_factors_->linear.data(), kick_factors_->angular.data()};
}

void Simulation::update_sizes() {
  kick_factors_->update(particles_, 0.5 * scene_.dt);
}

CollisionTracker::ContactData Simulation::tracked_data() const {
  CollisionTracker::ContactData data;
  if (!particles_.radius.empty()) data.radius = particles_.radius.data();
  if (history_.active()) {
    data.history = history_.values();
    data.history_width = history_.width();
    data.energy_slot = history_.energy_slot();
  }
  return data;
}

// Without a step the work is taken at the velocities as they are now.
ContactSums Simulation::evaluate_forces_now() {
  by_id_stale_ = true;
  (this->*measured_forces_)();
  if (particles_.radius.empty())
    forces::add_work<true, true, sizes::Seed>(dissipating_, particles_, size_view(), sums_);
  else
    forces::add_work<true, true, sizes::Disks>(dissipating_, particles_, size_view(), sums_);
  return sums_;
}

// The storage is re-sorted into cell order at every rebuild (the collision tracker and the
// contacts' memory keep their state by particle id, so nothing needs to follow the storage
// but the id map).
void Simulation::rebuild_list() {
  partition_stale_ = true;
  by_id_stale_ = true;
  const ContactHistory::Carried memory = history_.take(list_, id_);
  const auto open = tracker_.active() ? tracker_.open_by_pair()
                                      : std::vector<std::pair<std::uint64_t, std::int32_t>>{};
  if (options_.cell_order) sort_into_cell_order();
  list_.build(particles_, box_, box_.offset(step_), step_);
  history_.carry_over(memory, list_, id_);
  if (tracker_.active()) tracker_.carry_over(open, list_, id_);
}

void Simulation::sort_into_cell_order() {
  const std::vector<std::uint32_t> order = list_.cell_order(particles_, box_);
  Particles sorted;
  gather(particles_, order, sorted);
  particles_ = std::move(sorted);
  std::vector<std::uint32_t> ids(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) ids[k] = id_[order[k]];
  id_.swap(ids);
  update_sizes();
}

void Simulation::start_tracking(CollisionSink* sink) {
  tracker_.start(sink, list_, particles_, id_, box_, step_,
                 particles_.radius.empty() ? nullptr : particles_.radius.data());
  select_kernels();
}

void Simulation::stop_tracking() {
  if (!tracker_.active()) return;
  const CollisionTracker::ContactData data = tracked_data();
  tracker_.stop(step_, data.history, data.history_width, data.energy_slot);
  select_kernels();
}

double Simulation::kinetic_energy() const {
  const Particles& p = particles();
  double energy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.monodisperse()) {
      energy += 0.5 * kMass * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
      energy += 0.5 * kInertia * p.omega[i] * p.omega[i];
    } else {
      energy += 0.5 * p.mass_of(i) * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
      energy += 0.5 * p.inertia_of(i) * p.omega[i] * p.omega[i];
    }
  }
  return energy;
}

std::array<double, 2> Simulation::momentum() const {
  const Particles& p = particles();
  std::array<double, 2> total{0.0, 0.0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    total[0] += p.mass_of(i) * p.vx[i];
    total[1] += p.mass_of(i) * p.vy[i];
  }
  return total;
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t total = bytes(id_) + bytes(dissipating_) + list_.memory_bytes() +
                      tracker_.memory_bytes() + history_.memory_bytes() +
                      particles_.memory_bytes() + particles_by_id_.memory_bytes() +
                      bytes(kick_factors_->linear) + bytes(kick_factors_->angular);
  if (threaded_ != nullptr) total += threaded_->partition.memory_bytes();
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
    state.pair_first[p] = id_[list_.first()[p]];
    state.pair_second[p] = id_[list_.second()[p]];
  }
  const PeculiarDisplacements& books = list_.displacements();
  state.peculiar_dx.resize(n);
  state.peculiar_dy.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    state.peculiar_dx[id_[k]] = books.x[k];
    state.peculiar_dy[id_[k]] = books.y[k];
  }
  state.storage_ids = id_;
  state.max_peculiar_sq = books.max_sq;
  state.list_build_step = list_.build_step();
  state.list_builds = list_.builds();
  state.history = history_.state();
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
  const Particles& by_id = particles();
  if (state.particles.size() != n || state.peculiar_dx.size() != n ||
      state.peculiar_dy.size() != n || state.pair_first.size() != state.pair_second.size())
    throw std::invalid_argument("engine state does not belong to this scene (particle count " +
                                std::to_string(state.particles.size()) + ", expected " +
                                std::to_string(n) + ")");
  bool fields_fit = true;
  state.particles.for_each_field(
      [&](const std::vector<double>& field) { fields_fit = fields_fit && field.size() == n; });
  if (!fields_fit || state.particles.radius != by_id.radius)
    throw std::invalid_argument("engine state has other fields or radii than this scene's disks");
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
  NeighbourListState list;
  list.first.resize(state.pair_first.size());
  list.second.resize(state.pair_second.size());
  for (std::size_t p = 0; p < state.pair_first.size(); ++p) {
    list.first[p] = storage_index[state.pair_first[p]];
    list.second[p] = storage_index[state.pair_second[p]];
  }
  list.displacements.x.resize(n);
  list.displacements.y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    list.displacements.x[k] = state.peculiar_dx[ids[k]];
    list.displacements.y[k] = state.peculiar_dy[ids[k]];
  }
  list.displacements.max_sq = state.max_peculiar_sq;
  list.build_step = state.list_build_step;
  list.builds = state.list_builds;
  ContactHistory history = history_;
  history.restore(state.history, list.first.size());  // throws before anything changed

  step_ = state.step;
  id_ = std::move(ids);
  gather(state.particles, id_, particles_);
  list_.restore(std::move(list));
  history_ = std::move(history);
  update_sizes();
  partition_stale_ = true;
  by_id_stale_ = true;
  tracker_.restore(state.tracking ? sink : nullptr, state.pair_slot, state.open_collisions,
                   state.free_slots, list_, id_);
  select_kernels();
}

void Simulation::set_particles(const Particles& particles) {
  if (particles.size() != particles_.size())
    throw std::invalid_argument("set_particles: particle count differs from the scene's N");
  const std::vector<double> radii = Simulation::particles().radius;
  if (!particles.radius.empty() && particles.radius != radii)
    throw std::invalid_argument("set_particles: the radii differ from the scene's disks");
  particles_ = particles;
  particles_.radius = radii;
  std::iota(id_.begin(), id_.end(), 0u);
  update_sizes();
  history_.reset(history_.width(), history_.energy_slot(), list_.pair_count(),
                 history_.odd_slots());
  rebuild_list();
  sums_ = evaluate_forces_now();
}

}  // namespace spinshear::engine
