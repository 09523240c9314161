#pragma once
// The kernels of the step, one instantiation per combination of effects (effects.hpp). Each
// engine/src/kernels_<law>_<sizes>.cpp instantiates those of one normal law and one size
// policy (install_kernels_of), so that the product of the families compiles in parallel.
#include <algorithm>
#include <memory>

#include "effects.hpp"
#include "force_loop.hpp"
#include "integrator.hpp"
#include "size_policy.hpp"
#include "spinshear/engine/simulation.hpp"
#include "threaded_forces.hpp"

namespace spinshear::engine {

template <class Normal, class Sizes>
void Simulation::install_kernels_of() {
  using namespace effects;
  auto install = [this]<class... Effects>() { this->install_kernels<Normal, Sizes, Effects...>(); };
  dispatch(effects_, install, laws::Tangential{}, BodyTorques{}, Boundaries{}, Tracking{});
}

// The kernels of one combination of effects: the plain step, the measuring step, the
// measuring force evaluation without a step (diagnostics) and the potential energy; the law's
// parameters, computed once.
template <class Normal, class Sizes, class Tangential, class Torque, class Boundary, class Tracking>
void Simulation::install_kernels() {
  using Law = ContactLaw<Normal, Tangential>;
  law_params_ = std::make_shared<const typename Law::Params>(Law::params(scene_, box_.dt()));
  plain_step_ = &Simulation::step_impl<Law, Torque, Boundary, Tracking, Sizes, false>;
  measured_step_ = &Simulation::step_impl<Law, Torque, Boundary, Tracking, Sizes, true>;
  measured_forces_ =
      &Simulation::evaluate_forces<Law, Boundary, effects::Untracked, Sizes, true, false>;
  potential_ = &Simulation::potential_impl<Law, Boundary, Sizes>;
  if (history_.width() != Law::history_size)
    history_.reset(Law::history_size, effects::energy_slot<Tangential>(), list_.pair_count(),
                   effects::odd_slots<Tangential>());
}

template <class Law, class Torque, class Boundary, class Tracking, class Sizes, bool Measure>
void Simulation::step_impl() {
  if constexpr (!Measure) {
    if (threaded_ != nullptr) {
      threaded_step<Law, Torque, Boundary, Tracking, Sizes>();
      return;
    }
  }
  const std::size_t n = particles_.size();
  const double next_offset = Boundary::sheared ? box_.offset(step_ + 1) : 0.0;
  PeculiarDisplacements& books = list_.displacements();
  const integrator::DriftResult drift =
      integrator::kick_drift<Law::friction, Torque, Boundary, Sizes>(
          options_.vector, particles_, books, box_, scene_.tau, size_view(), 0, n, books.max_sq);
  books.max_sq = drift.max_sq;
  if (drift.outside && !integrator::reenter<Boundary>(particles_, box_, next_offset, 0, n))
    integrator::throw_non_finite(step_ + 1, box_.dt());
  ++step_;
  if (list_.needs_rebuild(box_, step_)) rebuild_list();
  evaluate_forces<Law, Boundary, Tracking, Sizes, Measure, true>();
  const sizes::View view = size_view();
  integrator::kick<Law::friction, Torque, Sizes>(options_.vector, particles_, 0.5 * box_.dt(),
                                                 scene_.tau, view, 0, n);
  if constexpr (Tracking::active && Law::dissipative)
    if (tracker_.energy_books()) add_tracked_work<Law, Sizes>();
  if constexpr (Measure)
    forces::add_work<Law::friction, Law::NormalLaw::dissipative, Sizes>(dissipating_, particles_,
                                                                        view, sums_);
}

template <class Law, class Boundary, class Tracking, class Sizes, bool Measure, bool Update,
          bool Books>
void Simulation::evaluate_forces() {
  constexpr bool energy_books = Tracking::active && Law::dissipative && Books;
  if constexpr (energy_books)
    if (!tracker_.energy_books())
      return evaluate_forces<Law, Boundary, Tracking, Sizes, Measure, Update, false>();
  const typename Law::Params& params = law_params<Law>();
  const double delta = Boundary::sheared ? box_.offset(step_) : 0.0;
  const sizes::View view = size_view();
  const forces::PairArrays arrays =
      forces::pair_arrays(particles_, view, Law::history_size > 0 ? history_.values() : nullptr);
  if constexpr (Tracking::active) tracker_.begin_step(list_.pair_count(), energy_books);
  forces::TrackingObserver<energy_books> tracking{
      tracker_.touching_pairs(), tracker_.pair_books(),
      energy_books ? tracker_.touching_contacts() : nullptr};
  dissipating_.clear();
  forces::MeasuringObserver<Law, Sizes> measuring{params, view, {}, &dissipating_};
  std::size_t touching;
  if constexpr (Measure && Tracking::active)
    touching = forces::accumulate<Law, Boundary, Sizes, Update>(
        params, particles_, arrays, list_, box_, delta, *scratch_, tracking, measuring);
  else if constexpr (Measure)
    touching = forces::accumulate<Law, Boundary, Sizes, Update>(params, particles_, arrays, list_,
                                                                box_, delta, *scratch_, measuring);
  else if constexpr (Tracking::active)
    touching = forces::accumulate<Law, Boundary, Sizes, Update>(params, particles_, arrays, list_,
                                                                box_, delta, *scratch_, tracking);
  else
    touching = forces::accumulate<Law, Boundary, Sizes, Update>(params, particles_, arrays, list_,
                                                                box_, delta, *scratch_);
  if constexpr (Tracking::active)
    tracker_.end_step(tracking.count, scratch_->flags.data(), list_, particles_, id_, box_, step_,
                      tracked_data());
  if constexpr (Law::history_size > 0 && Update) {
    // After the tracker, which reads the energy a closing collision's spring held.
    const double lost =
        history_.end_step(scratch_->flags.data(), scratch_->touching.data(), touching);
    if constexpr (Measure) measuring.sums.spring_energy_change -= lost;
  } else {
    (void)touching;
  }
  if constexpr (Measure) sums_ = measuring.sums;
}

// Each collision's own books (physics.md §12): the work its contact's friction and dashpot did
// in this step, by the formula of the engine's D and D_n, after the step's last kick.
template <class Law, class Sizes>
void Simulation::add_tracked_work() {
  const sizes::View view = size_view();
  const DissipatingContact* contacts = tracker_.touching_contacts();
  const double dt = box_.dt();
  for (std::size_t k = 0; k < tracker_.touching_count(); ++k) {
    double friction = 0.0, normal = 0.0;
    forces::contact_power<Law::friction, Law::NormalLaw::dissipative, Sizes>(
        contacts[k], particles_, view, friction, normal);
    tracker_.add_work<Law::friction, Law::NormalLaw::dissipative>(k, friction * dt, normal * dt);
  }
}

template <class Law, class Boundary, class Sizes>
double Simulation::potential_impl() const {
  const typename Law::Params& params = law_params<Law>();
  const double delta = box_.offset(step_);
  const sizes::View view = size_view();
  const std::uint32_t* first = list_.first().data();
  const std::uint32_t* second = list_.second().data();
  double energy = 0.0;
  for (std::size_t p = 0; p < list_.pair_count(); ++p) {
    const std::uint32_t i = first[p], j = second[p];
    const typename Sizes::Pair pair = Sizes::pair(view, i, j);
    const Separation s = box_.minimum_image(particles_.x[j] - particles_.x[i],
                                            particles_.y[j] - particles_.y[i], delta);
    const double overlap = pair.contact - std::sqrt(s.dx * s.dx + s.dy * s.dy);
    if (overlap > 0.0) energy += Law::NormalLaw::potential(params.normal, overlap, pair);
  }
  if constexpr (Law::history_size > 0)
    for (std::uint32_t p : history_.touching())
      energy += history_.values()[static_cast<std::size_t>(p) * Law::history_size +
                                  effects::energy_slot<typename Law::TangentialLaw>()];
  return energy;
}

// The plain step on several threads (thread_team.hpp): the kicks, the drift and the
// re-entries over the particle ranges of the pair partition, the pair loop over the same
// ranges (force_loop.hpp), the list rebuild, the collision events and the contacts' memory in
// order on one thread. Bitwise the serial step.
template <class Law, class Torque, class Boundary, class Tracking, class Sizes, bool Books>
void Simulation::threaded_step() {
  constexpr bool energy_books = Tracking::active && Law::dissipative && Books;
  if constexpr (energy_books)
    if (!tracker_.energy_books())
      return threaded_step<Law, Torque, Boundary, Tracking, Sizes, false>();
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
  PeculiarDisplacements& books = list_.displacements();
  t.finite.assign(ranges, 1);
  t.max_sq.assign(ranges, books.max_sq);
  {
    const sizes::View view = size_view();
    team.run([&](std::size_t range) {
      const std::size_t begin = part.particle_begin[range], end = part.particle_begin[range + 1];
      const integrator::DriftResult drift =
          integrator::kick_drift<Law::friction, Torque, Boundary, Sizes>(
              options_.vector, particles_, books, box_, tau, view, begin, end, t.max_sq[range]);
      t.max_sq[range] = drift.max_sq;
      if (drift.outside)
        t.finite[range] = integrator::reenter<Boundary>(particles_, box_, next_offset, begin, end);
    });
  }
  if (std::find(t.finite.begin(), t.finite.end(), 0) != t.finite.end())
    integrator::throw_non_finite(step_ + 1, box_.dt());
  books.max_sq = *std::max_element(t.max_sq.begin(), t.max_sq.end());
  ++step_;
  if (list_.needs_rebuild(box_, step_)) rebuild_list();
  if (partition_stale_) {
    part.build(list_, n, ranges);
    partition_stale_ = false;
  }

  const typename Law::Params& params = law_params<Law>();
  const double delta = Boundary::sheared ? box_.offset(step_) : 0.0;
  const std::size_t pairs = list_.pair_count();
  const sizes::View view = size_view();
  const forces::PairArrays arrays =
      forces::pair_arrays(particles_, view, Law::history_size > 0 ? history_.values() : nullptr);
  if constexpr (Tracking::active) tracker_.begin_step(pairs, energy_books);
  std::uint32_t* const touching = Tracking::active ? tracker_.touching_pairs() : nullptr;
  PairBooks* const pair_books = Tracking::active ? tracker_.pair_books() : nullptr;
  DissipatingContact* const contacts = energy_books ? tracker_.touching_contacts() : nullptr;
  t.tracked.assign(ranges, 0);
  t.touching.assign(ranges, 0);
  scratch_->reserve(pairs);
  team.run([&](std::size_t range) {
    forces::evaluate_crossing<Law, Boundary, Sizes>(params, arrays, list_, box_, delta, part,
                                                    range);
    team.barrier();
    const std::size_t first_pair = part.pair_begin[range];
    forces::TrackingObserver<energy_books> tracking{
        Tracking::active ? touching + first_pair : nullptr, pair_books,
        contacts != nullptr ? contacts + first_pair : nullptr};
    t.touching[range] =
        forces::accumulate_range<Law, Boundary, Sizes, Tracking::active, energy_books>(
            params, particles_, arrays, list_, box_, delta, part, range, *scratch_, tracking);
    t.tracked[range] = tracking.count;
    // Untracked, a range's forces are complete here: its particles take the last kick at once.
    if constexpr (!Tracking::active)
      integrator::kick<Law::friction, Torque, Sizes>(options_.vector, particles_, 0.5 * box_.dt(),
                                                     tau, view, part.particle_begin[range],
                                                     part.particle_begin[range + 1]);
  });
  if constexpr (Tracking::active) {
    // The touching pairs of each range, joined in range order: ascending, as the serial loop.
    std::size_t count = 0;
    for (std::size_t range = 0; range < ranges; ++range) {
      const std::size_t begin = part.pair_begin[range], found = t.tracked[range];
      std::copy(touching + begin, touching + begin + found, touching + count);
      if (contacts != nullptr)
        std::copy(contacts + begin, contacts + begin + found, contacts + count);
      count += found;
    }
    tracker_.end_step(count, scratch_->flags.data(), list_, particles_, id_, box_, step_,
                      tracked_data());
  }
  if constexpr (Law::history_size > 0)
    history_.end_step(scratch_->flags.data(), scratch_->touching.data(), part.pair_begin.data(),
                      t.touching.data(), ranges);
  if constexpr (Tracking::active) {
    team.run([&](std::size_t range) {
      integrator::kick<Law::friction, Torque, Sizes>(options_.vector, particles_, 0.5 * box_.dt(),
                                                     tau, view, part.particle_begin[range],
                                                     part.particle_begin[range + 1]);
    });
    if constexpr (energy_books) add_tracked_work<Law, Sizes>();
  }
}

}  // namespace spinshear::engine
