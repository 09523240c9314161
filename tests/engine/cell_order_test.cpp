// Cell order (docs/engine.md): the engine stores the particles sorted by neighbour-list cell,
// re-sorted at every list rebuild, and shows them by id. The storage follows the cells, and
// what a user sees (particles, collision records) is that of the unsorted engine up to the
// rounding of sums taken in another order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <tuple>

#include "spinshear/engine/simulation.hpp"
#include "support/engine_records.hpp"
#include "support/test_names.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;

Scene sheared_scene() {
  Scene s;
  s.nu = 0.7;
  s.box = 16.0;
  s.mu = 0.3;
  s.gamma_dot = 0.02;
  s.tau = 1e-4;
  s.seed = 21;
  return s;
}

TEST(CellOrder, StorageFollowsTheCellsAfterARebuild) {
  Simulation sim(sheared_scene());
  // Shuffle the ids: set_particles rebuilds the list and sorts the storage.
  Particles shuffled = sim.particles();
  std::vector<std::uint32_t> perm(shuffled.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
  Particles p = shuffled;
  for (auto field :
       {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy, &Particles::omega})
    for (std::size_t k = 0; k < perm.size(); ++k) (p.*field)[k] = (shuffled.*field)[perm[k]];
  sim.set_particles(p);

  const auto& id = sim.storage_ids();
  std::vector<std::uint32_t> sorted_ids = id;
  std::sort(sorted_ids.begin(), sorted_ids.end());
  for (std::size_t k = 0; k < sorted_ids.size(); ++k) ASSERT_EQ(sorted_ids[k], k);
  const double length = sim.box().length();
  const auto cells =
      static_cast<std::size_t>(std::floor(length / sim.neighbour_list().list_radius()));
  const double cell = length / static_cast<double>(cells);
  auto cell_of = [&](std::uint32_t i) {
    const auto row = std::min(static_cast<std::size_t>(sim.particles().y[i] / cell), cells - 1);
    const auto column = std::min(static_cast<std::size_t>(sim.particles().x[i] / cell), cells - 1);
    return row * cells + column;
  };
  std::size_t ids_out_of_order = 0;
  for (std::size_t k = 1; k < id.size(); ++k) {
    EXPECT_LE(cell_of(id[k - 1]), cell_of(id[k])) << "storage index " << k;
    ids_out_of_order += id[k - 1] > id[k];
  }
  EXPECT_GT(ids_out_of_order, id.size() / 4);  // the shuffled ids really were reordered
  // The particles are shown by id, as they were given.
  EXPECT_EQ(sim.particles().x, p.x);
  EXPECT_EQ(sim.particles().omega, p.omega);
}

using RecordKey = std::tuple<std::uint64_t, std::uint32_t, std::uint32_t>;
RecordKey key(const CollisionRecord& r) {
  return {r.first_step, r.i, r.j};
}

// Also with disks of two sizes and the tangential spring, whose memory follows the pairs
// through every re-sort.
Scene sized_spring_scene() {
  Scene s = sheared_scene();
  s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  s.box = 20.0;
  s.tangential = "spring";
  s.normal = "hertz";
  s.restitution = 0.8;
  return s;
}

class CellOrderScenes : public ::testing::TestWithParam<test_support::Named<Scene (*)()>> {};

TEST_P(CellOrderScenes, UsersSeeTheUnsortedEngineUpToRounding) {
  auto run = [](bool cell_order) {
    NumericalOptions options;
    options.cell_order = cell_order;
    Simulation sim(GetParam().value(), options);
    sim.advance(200);
    Recorder recorder;
    sim.start_tracking(&recorder);
    sim.advance(400);
    sim.stop_tracking();
    auto records = recorder.records;
    std::sort(records.begin(), records.end(),
              [](const auto& a, const auto& b) { return key(a) < key(b); });
    return std::pair{sim.particles(), records};
  };
  const auto [sorted, sorted_records] = run(true);
  const auto [plain, plain_records] = run(false);
  ASSERT_EQ(sorted.size(), plain.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    ASSERT_NEAR(sorted.x[i], plain.x[i], 1e-9) << "particle " << i;
    ASSERT_NEAR(sorted.vy[i], plain.vy[i], 1e-9) << "particle " << i;
    ASSERT_NEAR(sorted.omega[i], plain.omega[i], 1e-9) << "particle " << i;
  }
  ASSERT_EQ(sorted_records.size(), plain_records.size());
  EXPECT_GT(sorted_records.size(), 15u);
  for (std::size_t k = 0; k < sorted_records.size(); ++k) {
    const CollisionRecord &a = sorted_records[k], &b = plain_records[k];
    ASSERT_EQ(key(a), key(b));
    EXPECT_LT(a.i, a.j);
    EXPECT_EQ(a.last_step, b.last_step);
    EXPECT_EQ(a.interference, b.interference);
    EXPECT_NEAR(a.pre.kx, b.pre.kx, 1e-9);  // k points from i to j in both
    EXPECT_NEAR(a.post.ky, b.post.ky, 1e-9);
    EXPECT_NEAR(a.pre.xi_t, b.pre.xi_t, 1e-9);
    EXPECT_NEAR(a.friction_work, b.friction_work, 1e-12);
    EXPECT_NEAR(a.spring_energy, b.spring_energy, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, CellOrderScenes,
                         ::testing::Values(test_support::Named<Scene (*)()>{"seed", &sheared_scene},
                                           test_support::Named<Scene (*)()>{
                                               "two_sizes_hertz_spring", &sized_spring_scene}),
                         test_support::by_name);

}  // namespace
}  // namespace spinshear::engine
