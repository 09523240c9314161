#include "spinshear/engine/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <ostream>

#include "support/test_names.hpp"

namespace spinshear::engine {
namespace {

TEST(Scene, ParticleCountAndRealisedAreaFraction) {
  Scene s;
  s.nu = 0.7;
  s.box = 200.0;
  EXPECT_EQ(s.particle_count(), 8913u);  // the reference scene of the benchmark
  EXPECT_NEAR(s.realised_nu(), 8913 * M_PI / 40000.0, 1e-15);
}

struct InvalidCase {
  const char* key;
  const char* value;  // what mutate sets the key to
  void (*mutate)(Scene&);
  const char* range_text;
};

void PrintTo(const InvalidCase& c, std::ostream* out) {
  *out << c.key << " = " << c.value << ", outside " << c.range_text;
}

class InvalidScene : public ::testing::TestWithParam<InvalidCase> {};

TEST_P(InvalidScene, NamesTheKeyAndItsRange) {
  Scene s;
  GetParam().mutate(s);
  try {
    validate(s);
    FAIL() << "expected a SceneError for " << GetParam().key;
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), GetParam().key);
    EXPECT_NE(std::string(e.what()).find(GetParam().range_text), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Section1, InvalidScene,
    ::testing::Values(
        InvalidCase{"nu", "0.0", [](Scene& s) { s.nu = 0.0; }, "(0, 0.9069)"},
        InvalidCase{"nu", "0.95", [](Scene& s) { s.nu = 0.95; }, "(0, 0.9069)"},
        InvalidCase{"mu", "-0.1", [](Scene& s) { s.mu = -0.1; }, ">= 0"},
        InvalidCase{"gamma_dot", "-1e-3", [](Scene& s) { s.gamma_dot = -1e-3; }, ">= 0"},
        InvalidCase{"dt", "0.2", [](Scene& s) { s.dt = 0.2; }, "(0, 0.2)"},
        InvalidCase{"dt", "0.0", [](Scene& s) { s.dt = 0.0; }, "(0, 0.2)"},
        InvalidCase{"box", "7.9", [](Scene& s) { s.box = 7.9; }, ">= 8"},
        InvalidCase{"tau", "nan", [](Scene& s) { s.tau = std::nan(""); }, "finite"},
        InvalidCase{"restitution", "0.0", [](Scene& s) { s.restitution = 0.0; }, "(0, 1]"},
        InvalidCase{"restitution", "1.01", [](Scene& s) { s.restitution = 1.01; }, "(0, 1]"},
        InvalidCase{"restitution", "nan", [](Scene& s) { s.restitution = std::nan(""); },
                    "(0, 1]"}),
    [](const ::testing::TestParamInfo<InvalidCase>& param) {
      return test_support::test_name(std::string(param.param.key) + " " + param.param.value);
    });

TEST(Scene, EffectsFollowTheParameters) {
  Scene s;
  s.mu = 0.0;
  s.tau = 0.0;
  s.gamma_dot = 0.0;
  EffectSet e = effects_of(s);
  EXPECT_FALSE(e.friction);
  EXPECT_FALSE(e.torque);
  EXPECT_FALSE(e.shear);
  s.mu = 0.3;
  s.tau = 1e-6;
  s.gamma_dot = 1e-3;
  e = effects_of(s);
  EXPECT_TRUE(e.friction);
  EXPECT_TRUE(e.torque);
  EXPECT_TRUE(e.shear);
}

TEST(Scene, FrictionRuleNames) {
  EXPECT_EQ(friction_rule_from_string("capped"), FrictionRule::capped);
  EXPECT_EQ(friction_rule_from_string("sign"), FrictionRule::sign);
  EXPECT_THROW(friction_rule_from_string("static"), SceneError);
}

}  // namespace
}  // namespace spinshear::engine
