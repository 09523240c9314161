#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "spinshear/engine/simulation.hpp"
#include "support/brute_force.hpp"
#include "support/test_names.hpp"

namespace spinshear::engine {
namespace {

class Placement : public ::testing::TestWithParam<double> {};

TEST_P(Placement, NoOverlapAtStepZero) {
  Scene s;
  s.nu = GetParam();
  s.box = s.nu > 0.8 ? 60.0 : 30.0;  // dense states need room for defects (docs/engine.md)
  s.seed = 11;
  Simulation sim(s);
  EXPECT_EQ(sim.size(), s.particle_count());
  EXPECT_TRUE(test_support::brute_pairs(sim, 2.0).empty())
      << "overlapping pairs at step 0, nu " << s.nu;
  EXPECT_GE(sim.placement().min_distance, 2.0);
  for (std::size_t i = 0; i < sim.size(); ++i) {
    EXPECT_GE(sim.particles().x[i], 0.0);
    EXPECT_LT(sim.particles().x[i], s.box);
    EXPECT_GE(sim.particles().y[i], 0.0);
    EXPECT_LT(sim.particles().y[i], s.box);
  }
}

INSTANTIATE_TEST_SUITE_P(AreaFractions, Placement,
                         ::testing::Values(0.05, 0.3, 0.7, 0.8, 0.82, 0.85));

TEST(Placement, ImpossibleDensePackingIsAClearError) {
  Scene s;
  s.nu = 0.85;
  s.box = 8.0;
  try {
    Simulation sim(s);
    FAIL() << "17 disks at nu = 0.85 in an 8 a box should not fit";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "nu");
    EXPECT_NE(std::string(e.what()).find("larger box"), std::string::npos) << e.what();
  }
}

TEST(InitialVelocities, LinearProfileZeroPeculiarMomentumAndSlavedSpin) {
  Scene s;
  s.nu = 0.5;
  s.box = 40.0;
  s.gamma_dot = 0.01;
  Simulation sim(s);
  const auto& p = sim.particles();
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    cx += p.vx[i] - s.gamma_dot * (p.y[i] - 0.5 * s.box);
    cy += p.vy[i];
    EXPECT_EQ(p.omega[i], -0.5 * s.gamma_dot);
  }
  EXPECT_NEAR(cx / static_cast<double>(sim.size()), 0.0, 1e-15);
  EXPECT_NEAR(cy / static_cast<double>(sim.size()), 0.0, 1e-15);
}

}  // namespace
}  // namespace spinshear::engine

namespace spinshear::engine {
namespace {

struct SizedCase {
  const char* name;
  const char* sizes;
  double nu;
  double box = 50.0;
};

void PrintTo(const SizedCase& c, std::ostream* out) {
  *out << c.sizes << " at nu " << c.nu << " in a box of " << c.box;
}
class SizedPlacement : public ::testing::TestWithParam<SizedCase> {};

// Disks of several sizes are placed without overlap (r_i + r_j apart) up to ν = 0.85, with
// the radii of their distribution and the realised ν = Σ π r_i² / L².
TEST_P(SizedPlacement, NoOverlapAtStepZeroUpToNu085) {
  Scene s;
  s.nu = GetParam().nu;
  s.sizes = size_distribution_from_string(GetParam().sizes);
  s.box = GetParam().box;
  s.seed = 12;
  Simulation sim(s);
  const Particles& p = sim.particles();
  ASSERT_EQ(p.radius.size(), sim.size());
  double area = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    area += M_PI * p.radius[i] * p.radius[i];
    EXPECT_GE(p.x[i], 0.0);
    EXPECT_LT(p.x[i], s.box);
    EXPECT_GE(p.y[i], 0.0);
    EXPECT_LT(p.y[i], s.box);
  }
  EXPECT_NEAR(area / (s.box * s.box), s.realised_nu(), 1e-12);
  EXPECT_NEAR(s.realised_nu(), s.nu, 0.01);
  std::size_t overlapping = 0;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const Separation d = sim.box().minimum_image(p.x[j] - p.x[i], p.y[j] - p.y[i], 0.0);
      overlapping += std::hypot(d.dx, d.dy) < p.radius[i] + p.radius[j];
    }
  EXPECT_EQ(overlapping, 0u) << GetParam().sizes << " at nu " << s.nu;
  EXPECT_GE(sim.placement().min_distance, 2.0);
}

INSTANTIATE_TEST_SUITE_P(
    Distributions, SizedPlacement,
    ::testing::Values(SizedCase{"bidisperse_03", "bidisperse,ratio=1.4,fraction=0.5", 0.3},
                      SizedCase{"bidisperse_08", "bidisperse,ratio=1.4,fraction=0.5", 0.8},
                      SizedCase{"bidisperse_085", "bidisperse,ratio=1.4,fraction=0.5", 0.85, 60.0},
                      SizedCase{"bidisperse_ratio2_083", "bidisperse,ratio=2,fraction=0.8", 0.83,
                                100.0},
                      SizedCase{"uniform_085", "uniform,min=0.8,max=1.2", 0.85, 100.0},
                      SizedCase{"lognormal_082", "lognormal,sigma=0.2", 0.82}),
    test_support::by_name);

// The smallest box validate() accepts for large disks is one the placement can use: a box too
// small for the placement's list is refused by name, not by the list's own error mid-placement.
TEST(SizedPlacement, TheSmallestValidBoxIsOneThePlacementCanUse) {
  Scene s;
  s.nu = 0.5;
  s.sizes = size_distribution_from_string("bidisperse,ratio=4,fraction=0.9");
  s.box = 25.5;  // three cells of 2 r_max + 0.3 fit, three of 2.006 r_max + 0.5 do not
  try {
    validate(s);
    ADD_FAILURE() << "box = 25.5 with disks up to r = 4 was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "box");
    EXPECT_NE(std::string(e.what()).find("box must be >= 25.572"), std::string::npos) << e.what();
  }
  s.box = 25.6;
  EXPECT_NO_THROW(validate(s));
  EXPECT_NO_THROW(Simulation{s});
}

// Δt resolves the smallest pair's contact: its bound shrinks with the smallest radius.
TEST(SceneValidation, TheTimeStepBoundFollowsTheSmallestDisk) {
  Scene s;
  s.nu = 0.5;
  s.box = 40.0;
  s.sizes = size_distribution_from_string("uniform,min=0.25,max=0.4");
  s.dt = 0.19;  // fine for disks of radius a, about 3 steps a contact for r = 0.25
  try {
    validate(s);
    ADD_FAILURE() << "dt = 0.19 with disks of r = 0.25 was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "dt");
    EXPECT_NE(std::string(e.what()).find("dt must be < 0.05 [t_col] for disks down to r = 0.25"),
              std::string::npos)
        << e.what();
  }
  s.dt = 0.04;
  EXPECT_NO_THROW(validate(s));
}

// The sign rule discretises the Coulomb law only: with the spring it would change nothing but the
// run's id, so it is refused by name.
TEST(SceneValidation, TheSignRuleWithTheSpringIsRefused) {
  Scene s;
  s.tangential = "spring";
  s.friction = FrictionRule::sign;
  try {
    validate(s);
    ADD_FAILURE() << "friction = sign with tangential = spring was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "friction");
    EXPECT_NE(std::string(e.what()).find("tangential = 'coulomb'"), std::string::npos) << e.what();
  }
  s.friction = FrictionRule::capped;
  EXPECT_NO_THROW(validate(s));
}

// Below jamming the compression gives a mixed, disordered packing; above it the disks are
// laid in rows sorted by size (demixed), which the warm-up mixes.
TEST(SizedPlacement, IsMixedBelowJamming) {
  Scene s;
  s.nu = 0.8;
  s.box = 60.0;
  s.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  Simulation sim(s);
  EXPECT_GT(sim.placement().inflation_iterations, 0u);  // compressed, not laid in rows
  // The small disks are spread over the box, not gathered in a band of it.
  std::vector<std::size_t> small_in_band(6, 0);
  for (std::size_t i = 0; i < sim.size(); ++i)
    if (sim.particles().radius[i] == 1.0)
      ++small_in_band[static_cast<std::size_t>(sim.particles().y[i] / 10.0)];
  for (std::size_t count : small_in_band) EXPECT_GT(count, sim.size() / 20);
}

// Issue 29, item 2: a lognormal σ = 0.2 at ν = 0.85 in a moderate box jams the compression
// (near 0.83) and does not fit in rows (that needs L ≈ 300): the refusal names the key and the
// ν each way reaches, and the ν it proposes is one the placement reaches.
TEST(SizedPlacement, ANuOutOfReachIsRefusedNamingTheReachableNu) {
  Scene s;
  s.nu = 0.85;
  s.box = 80.0;
  s.sizes = size_distribution_from_string("lognormal,sigma=0.2");
  s.seed = 12;
  double proposed = 0.0;
  try {
    Simulation sim(s);
    ADD_FAILURE() << "lognormal sigma = 0.2 at nu = 0.85 in L = 80 was placed";
  } catch (const SceneError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.key(), "nu");
    EXPECT_NE(message.find("the compression jams above nu = 0.8"), std::string::npos) << message;
    EXPECT_NE(message.find("rows sorted by size fit up to nu = 0."), std::string::npos) << message;
    const std::string bound = "use nu <= about ";
    const auto at = message.find(bound);
    ASSERT_NE(at, std::string::npos) << message;
    proposed = std::stod(message.substr(at + bound.size()));
  }
  EXPECT_GT(proposed, 0.8);
  EXPECT_LT(proposed, 0.85);
  s.nu = proposed;
  const Simulation placed(s);
  EXPECT_GE(placed.placement().min_distance, 2.0);
}

TEST(SizeDistribution, RadiiFollowTheDistributionWhateverTheSeed) {
  const SizeDistribution bidisperse =
      size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.25");
  const std::vector<double> a = disk_radii(bidisperse, 1000, 1),
                            b = disk_radii(bidisperse, 1000, 2);
  EXPECT_NE(a, b);  // another order of the ids
  EXPECT_EQ(std::count(a.begin(), a.end(), 1.0), 250);
  EXPECT_EQ(std::count(b.begin(), b.end(), 1.0), 250);
  EXPECT_EQ(std::count(a.begin(), a.end(), 1.4), 750);
  const SizeDistribution lognormal = size_distribution_from_string("lognormal,sigma=0.2");
  const std::vector<double> r = disk_radii(lognormal, 20000, 3);
  double mean = 0.0, log_mean = 0.0, log_square = 0.0;
  for (double x : r) {
    mean += x / 20000.0;
    log_mean += std::log(x) / 20000.0;
    log_square += std::log(x) * std::log(x) / 20000.0;
  }
  EXPECT_NEAR(mean, 1.0, 1e-4);  // the mean radius is a
  EXPECT_NEAR(std::sqrt(log_square - log_mean * log_mean), 0.2, 1e-3);
  EXPECT_TRUE(disk_radii(SizeDistribution{}, 10, 1).empty());  // the seed's disks: no radii
}

TEST(SizeDistribution, TextReadsBackAndBadValuesNameTheirKey) {
  for (const char* text : {"monodisperse", "bidisperse,ratio=1.4,fraction=0.5",
                           "uniform,min=0.8,max=1.2", "lognormal,sigma=0.25"})
    EXPECT_EQ(to_string(size_distribution_from_string(text)), text);
  EXPECT_EQ(to_string(size_distribution_from_string("bidisperse")),
            "bidisperse,ratio=1.4,fraction=0.5");
  for (const auto& [text, message] : std::vector<std::pair<const char*, const char*>>{
           {"trimodal", "kind must be 'monodisperse', 'bidisperse', 'uniform' or 'lognormal'"},
           {"bidisperse,ratio=5", "ratio must be in [1, 4], got 5"},
           {"bidisperse,fraction=1", "fraction must be in (0, 1), got 1"},
           {"bidisperse,sigma=0.2", "has no key 'sigma' (its keys: ratio and fraction)"},
           {"uniform,min=1.2,max=0.8", "min must be < max"},
           {"lognormal,sigma=x", "sigma = 'x' is not a number"},
           {"bidisperse,ratio", "'ratio' is not key=value"}}) {
    try {
      size_distribution_from_string(text);
      FAIL() << text << " was accepted";
    } catch (const SceneError& e) {
      EXPECT_EQ(e.key(), "size_distribution");
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace spinshear::engine
