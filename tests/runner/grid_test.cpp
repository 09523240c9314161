// The grid expansion as a pure function: blocks, [scene] settings and overrides in, grid points
// out, without a campaign file.
#include <gtest/gtest.h>

#include "spinshear/runner/campaign_grid.hpp"

namespace spinshear::runner::campaign_file {
namespace {

Axis axis(const std::string& name, std::vector<double> values) {
  Axis a{name, {1, "grid." + name}, {}};
  for (double v : values) a.values.push_back({v, {1, "grid." + name}});
  return a;
}

GridBlock block_of(const std::string& name, std::vector<Axis> axes, bool valid = true) {
  GridBlock b;
  b.name = name;
  b.origin.line = 1;
  b.origin.key = "grid";
  b.axes = std::move(axes);
  b.valid = valid;
  return b;
}

Condition condition(const std::string& key, std::vector<double> values,
                    std::optional<double> minimum = std::nullopt) {
  Condition c;
  c.key = key;
  c.values.assign(values.begin(), values.end());
  c.minimum = minimum;
  return c;
}

std::vector<GridPoint> expand(const std::vector<GridBlock>& blocks, const Settings& scene,
                              std::vector<Override>& overrides, std::uint64_t replicas = 1) {
  std::vector<GridPoint> points;
  expand_grid(blocks, scene, 3, overrides, replicas,
              [&points](const GridPoint& g) { points.push_back(g); });
  return points;
}

TEST(GridExpansion, CombinesTheAxesInAFixedOrderWithTheSceneAndTheRegistryDefaults) {
  const GridBlock block = block_of("g", {axis("mu", {0.5, 0.1}), axis("nu", {0.3, 0.7})});
  Settings scene;
  scene.set_real("gamma_dot", 0.02, {4, "scene.gamma_dot"});
  std::vector<Override> none;
  const auto points = expand({block}, scene, none);
  ASSERT_EQ(points.size(), 4u);
  // ν outermost, then μ, whatever the order of the axes in the block.
  EXPECT_EQ(points[0].point.nu, 0.3);
  EXPECT_EQ(points[0].point.mu, 0.5);
  EXPECT_EQ(points[1].point.mu, 0.1);
  EXPECT_EQ(points[2].point.nu, 0.7);
  for (const auto& p : points) {
    EXPECT_EQ(p.point.gamma_dot, 0.02);
    EXPECT_EQ(p.settings.find("gamma_dot")->origin.line, 4u);
    EXPECT_EQ(p.point.tau, 0.0);  // no torque anywhere: tau = 0
    EXPECT_EQ(p.replicas, 1u);
  }
  // No γ̇ in the scene either: the registry's default for the point, and left out of the
  // settings so that resolve takes it (or the initial file gives it, for ν).
  const auto defaults = expand({block}, Settings{}, none);
  EXPECT_EQ(defaults[0].point.gamma_dot,
            std::get<double>(schema::find_parameter("gamma_dot")->default_value));
  EXPECT_EQ(defaults[0].settings.find("gamma_dot"), nullptr);
}

TEST(GridExpansion, OverridesApplyInFileOrderAndOneFormReplacesTheOther) {
  const GridBlock block = block_of("g", {axis("nu", {0.3, 0.7}), axis("tau_scaled", {0, 5})});
  Settings scene;
  scene.set_real("warmup_strain", 2.0, {4, "scene.warmup_strain"});
  Override first;
  first.index = 1;
  first.where.push_back(condition("nu", {0.7}));
  first.set.set_real("warmup_time", 100.0, {9, "override[1].set.warmup_time"});
  first.set.replicas = Sourced<std::uint64_t>{3, {}};
  Override second;
  second.index = 2;
  second.where.push_back(condition("tau_scaled", {}, 1.0));
  second.set.set_real("box", 60.0, {12, "override[2].set.box"});
  std::vector<Override> overrides{first, second};
  const auto points = expand({block}, scene, overrides, 2);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_EQ(overrides[0].matched, 2u);
  EXPECT_EQ(overrides[1].matched, 2u);
  const GridPoint& dense_torqued = points[3];
  EXPECT_EQ(dense_torqued.point.nu, 0.7);
  EXPECT_EQ(dense_torqued.point.form, schema::TorqueForm::tau_scaled);
  EXPECT_EQ(dense_torqued.overrides, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(dense_torqued.settings.find("warmup_strain"), nullptr);  // replaced by the time
  EXPECT_EQ(std::get<double>(dense_torqued.settings.find("warmup_time")->value), 100.0);
  EXPECT_EQ(std::get<double>(dense_torqued.settings.find("box")->value), 60.0);
  EXPECT_EQ(dense_torqued.replicas, 3u);
  EXPECT_EQ(points[0].replicas, 2u);
  EXPECT_TRUE(points[0].overrides.empty());
  EXPECT_NE(points[0].settings.find("warmup_strain"), nullptr);
  // The size of the plan before it is made: points × the most replicas an override asks for.
  EXPECT_EQ(grid_runs(block, 2, overrides), 12.0);
}

TEST(GridExpansion, AnyIdentityParameterIsAnAxisAfterTheTorqueAndAWhereKey) {
  // restitution before friction (the registry's order), both inside ν, whatever the block says.
  Axis friction{"friction", {2, "grid.friction"}, {}};
  friction.values = {{std::string("capped"), {2, "grid.friction"}},
                     {std::string("sign"), {2, "grid.friction"}}};
  const GridBlock block =
      block_of("g", {friction, axis("restitution", {0.9, 1.0}), axis("nu", {0.3, 0.7})});
  Settings scene;
  scene.set_real("warmup_time", 50.0, {4, "scene.warmup_time"});
  Override damped;
  damped.index = 1;
  damped.where.push_back(condition("restitution", {0.9}));
  Condition sign;
  sign.key = "friction";
  sign.values = {std::string("sign")};
  damped.where.push_back(sign);
  damped.set.set_real("box", 60.0, {12, "override[1].set.box"});
  Override by_dt;  // dt is no axis here: the point has [scene]'s value, else the default
  by_dt.index = 2;
  by_dt.where.push_back(condition("dt", {0.01}));
  by_dt.set.set_real("overlap_limit", 0.2, {14, "override[2].set.overlap_limit"});
  std::vector<Override> overrides{damped, by_dt};
  const auto points = expand({block}, scene, overrides);
  ASSERT_EQ(points.size(), 8u);
  EXPECT_EQ(points[0].point.other_axes, (std::vector<std::string>{"restitution", "friction"}));
  EXPECT_EQ(std::get<double>(points[0].point.value("restitution")), 0.9);
  EXPECT_EQ(std::get<std::string>(points[0].point.value("friction")), "capped");
  EXPECT_EQ(std::get<std::string>(points[1].point.value("friction")), "sign");
  EXPECT_EQ(std::get<double>(points[2].point.value("restitution")), 1.0);
  EXPECT_EQ(points[3].point.nu, 0.3);
  EXPECT_EQ(points[4].point.nu, 0.7);
  EXPECT_EQ(std::get<double>(points[1].settings.find("restitution")->value), 0.9);
  EXPECT_EQ(points[1].settings.find("restitution")->origin.key, "grid.restitution");
  EXPECT_EQ(points[1].point.describe(),
            "nu = 0.3, mu = 0.3, gamma_dot = 0.001, tau = 0, restitution = 0.9, friction = 'sign'");
  EXPECT_EQ(overrides[0].matched, 2u);  // e = 0.9 with the sign rule, at both ν
  EXPECT_EQ(points[1].overrides, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(overrides[1].matched, 8u);
  EXPECT_EQ(std::get<double>(points[0].point.value("warmup_time")), 50.0);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(points[0].point.value("velocity_noise")));
  EXPECT_EQ(grid_runs(block, 1, overrides), 8.0);

  // An axis in one form replaces [scene]'s other form.
  const GridBlock strains = block_of("s", {axis("nu", {0.3}), axis("warmup_strain", {1, 3})});
  std::vector<Override> none;
  const auto warm = expand({strains}, scene, none);
  ASSERT_EQ(warm.size(), 2u);
  EXPECT_EQ(warm[1].settings.find("warmup_time"), nullptr);
  EXPECT_EQ(std::get<double>(warm[1].settings.find("warmup_strain")->value), 3.0);
}

TEST(GridExpansion, AnInvalidBlockOrOverrideIsLeftOut) {
  const GridBlock good = block_of("good", {axis("nu", {0.3})});
  const GridBlock bad = block_of("bad", {axis("nu", {0.5})}, false);
  Override broken;
  broken.index = 1;
  broken.valid = false;
  broken.set.set_real("box", 60.0, {});
  std::vector<Override> overrides{broken};
  const std::vector<GridBlock> blocks{good, bad};  // GridPoint::block points into these
  const auto points = expand(blocks, Settings{}, overrides);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].block->name, "good");
  EXPECT_EQ(points[0].settings.find("box"), nullptr);
  EXPECT_EQ(overrides[0].matched, 0u);
}

}  // namespace
}  // namespace spinshear::runner::campaign_file
