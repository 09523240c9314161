// The contacts' memory (engine/contact_history.hpp) is kept by pair identity: it survives the
// rebuilds of the list whatever their schedule, the Lees–Edwards crossing of a contact (the
// image changes, the contact does not), and is carried by the pairs' ids, not their indices.
#include "spinshear/engine/contact_history.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "spinshear/engine/simulation.hpp"

namespace spinshear::engine {
namespace {

Scene spring_scene() {
  Scene s;
  s.nu = 0.75;
  s.box = 16.0;
  s.mu = 0.4;
  s.tangential = "spring";
  s.gamma_dot = 0.05;
  s.seed = 31;
  s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  return s;
}

// A thin skin rebuilds the list every few dozen steps (each rebuild re-sorts the storage), a
// thick one seldom: the springs, carried across every rebuild, give the same motion up to the
// rounding of sums taken in another order.
TEST(ContactHistory, SurvivesAnyScheduleOfRebuilds) {
  auto run = [](double skin, bool cell_order) {
    NumericalOptions options;
    options.skin = skin;
    options.cell_order = cell_order;
    Simulation sim(spring_scene(), options);
    sim.advance(300);
    return std::pair{sim.particles(), sim.neighbour_list().builds()};
  };
  const auto [often, often_builds] = run(0.05, true);
  const auto [seldom, seldom_builds] = run(0.8, false);
  EXPECT_GE(often_builds, 6u);
  EXPECT_LE(seldom_builds, 2u);
  double largest = 0;
  for (std::size_t i = 0; i < often.size(); ++i) {
    largest = std::max(largest, std::abs(often.x[i] - seldom.x[i]));
    largest = std::max(largest, std::abs(often.omega[i] - seldom.omega[i]));
  }
  EXPECT_LT(largest, 1e-10);
  // A lost memory would show: the same scene with the springs cut at every rebuild differs.
  Scene coulomb = spring_scene();
  coulomb.tangential = "coulomb";
  Simulation other(coulomb);
  other.advance(300);
  double apart = 0;
  for (std::size_t i = 0; i < often.size(); ++i)
    apart = std::max(apart, std::abs(often.omega[i] - other.particles().omega[i]));
  EXPECT_GT(apart, 1e-6);
}

// A contact across the sheared boundary, during which one disk re-enters through y = L, keeps
// its spring: step by step its forces are those of the same pair inside the box.
TEST(ContactHistory, AContactKeepsItsSpringThroughALeesEdwardsCrossing) {
  Scene s;
  s.nu = 2.0 * M_PI / 100.0;
  s.box = 10.0;
  s.mu = 0.4;
  s.tangential = "spring";
  s.gamma_dot = 0.03;
  Simulation across(s);
  across.advance(1234);
  const double delta = across.offset(), u = across.box().image_velocity();
  Particles p = across.particles();
  p.x = {2.0, std::fmod(3.2 - delta + 10.0, 10.0)};
  p.y = {9.99, 1.58};        // j's image at (3.2, 11.58), 1.984 a from i
  p.vx = {0.01, -0.02 - u};  // j's image moves at −0.02: the pair barely slides
  p.vy = {0.02, -0.004};
  p.omega = {0.02, -0.01};
  across.set_particles(p);
  Simulation inside(s);
  inside.advance(1234);
  Particles q = p;
  q.x = {2.0, 3.2};
  q.y = {4.99, 6.58};
  q.vx = {0.01, -0.02};
  inside.set_particles(q);
  bool crossed = false;
  std::size_t touching = 0;
  for (int k = 0; k < 150; ++k) {
    across.advance(1);
    inside.advance(1);
    crossed = crossed || across.particles().y[0] < 5.0;
    touching += !across.contact_history().touching().empty();
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_NEAR(across.particles().fx[i], inside.particles().fx[i], 1e-12) << "step " << k;
      ASSERT_NEAR(across.particles().torque[i], inside.particles().torque[i], 1e-12)
          << "step " << k;
    }
  }
  EXPECT_TRUE(crossed) << "disk i re-entered at y = 0 during the contact";
  EXPECT_GT(touching, 100u);
  EXPECT_GT(std::abs(across.particles().torque[0]), 1e-6);
}

// The carrier keys the memory by the particles' ids: a list of the same pairs in another
// order and over another storage order gets each pair's memory back, with the values that are
// a vector from the first disk to the second turned when the pair is listed the other way.
TEST(ContactHistory, IsCarriedByThePairsIds) {
  Particles p;
  p.resize(4);
  p.x = {1.0, 2.5, 6.0, 7.5};
  p.y = {1.0, 1.0, 6.0, 6.0};
  const LeesEdwardsBox box(12.0, 0.0, 0.01);
  NeighbourList list = NeighbourList::for_contacts(1.0, 0.3);
  list.build(p, box, 0.0, 0);
  ASSERT_EQ(list.pair_count(), 2u);
  ContactHistory history;
  history.reset(3, 2, list.pair_count(), 1u);  // slot 0 changes sign under a swap
  std::vector<std::uint32_t> id = {0, 1, 2, 3};
  const std::uint8_t touching[] = {1, 1};
  const std::uint32_t pairs[] = {0, 1};
  for (std::size_t k = 0; k < 6; ++k) history.values()[k] = static_cast<double>(k + 1);
  history.end_step(touching, pairs, 2);
  const ContactHistory::Carried carried = history.take(list, id);
  // The storage reversed: the pairs come in the other order, over other indices.
  Particles reversed = p;
  for (auto field : {&Particles::x, &Particles::y})
    for (std::size_t k = 0; k < 4; ++k) (reversed.*field)[k] = (p.*field)[3 - k];
  std::vector<std::uint32_t> reversed_id = {3, 2, 1, 0};
  list.build(reversed, box, 0.0, 0);
  history.carry_over(carried, list, reversed_id);
  ASSERT_EQ(history.touching().size(), 2u);
  for (std::uint32_t q : history.touching()) {
    const std::uint32_t a = reversed_id[list.first()[q]], b = reversed_id[list.second()[q]];
    ASSERT_GT(a, b);  // both pairs are now listed higher id first
    const double expected_first = std::min(a, b) == 0 ? 1.0 : 4.0;  // pair (0,1): 1, 2, 3
    EXPECT_EQ(history.values()[q * 3], -expected_first);
    EXPECT_EQ(history.values()[q * 3 + 1], expected_first + 1.0);
  }
  // A contact that ends loses its memory and counts the energy it held.
  const std::uint8_t none[] = {0, 0};
  EXPECT_EQ(history.end_step(none, pairs, 0), 3.0 + 6.0);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(history.values()[k], 0.0);
}

}  // namespace
}  // namespace spinshear::engine
