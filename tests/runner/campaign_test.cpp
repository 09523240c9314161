// Parsing and expansion of campaign files into RunSpecs (docs/campaigns.md).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "spinshear/runner/run_one.hpp"
#include "support/campaigns.hpp"

namespace spinshear::runner {
namespace {

using test_support::contains;
using test_support::errors_of;
using test_support::parse;

const char* kSmall = R"(
[campaign]
name = "small"
seed = 7
replicas = 2

[scene]
box = 40
dt = 0.01
warmup_strain = 1.0
measure_time = 100.0
sample_interval = 20
record = { collisions = true, samples = false }
checkpoint_seconds = 120

[grid]
nu = [0.3, 0.7]
mu = [0.5]
gamma_dot = [1e-3, 2e-3]
tau_scaled = [0, 1, 2.5]

[[override]]
where = { nu = 0.3 }
set = { box = 60 }
)";

TEST(CampaignExpansion, IsTheFullGridTimesReplicas) {
  const Campaign c = parse(kSmall);
  EXPECT_EQ(c.name, "small");
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.replicas, 2u);
  ASSERT_EQ(c.runs.size(), 2u * 1u * 2u * 3u * 2u);
  std::map<std::tuple<double, double, double, double, std::uint64_t>, int> seen;
  for (const auto& run : c.runs) {
    const auto& s = run.spec.scene;
    ++seen[{s.nu, s.mu, s.gamma_dot, run.spec.tau_scaled(), run.spec.replica}];
    EXPECT_TRUE(s.nu == 0.3 || s.nu == 0.7);
    EXPECT_EQ(s.mu, 0.5);
    EXPECT_TRUE(s.gamma_dot == 1e-3 || s.gamma_dot == 2e-3);
    EXPECT_EQ(s.dt, 0.01);
    EXPECT_EQ(run.grid, "grid");
  }
  EXPECT_EQ(seen.size(), c.runs.size()) << "every grid point × replica exactly once";
}

TEST(CampaignExpansion, ConvertsWindowsToStepsAndKeepsTheRecordingAndCheckpointSettings) {
  const Campaign c = parse(kSmall);
  for (const auto& run : c.runs) {
    const auto& p = run.spec.protocol;
    // Strain 1 at γ̇ Δt = 1e-5 or 2e-5; time 100 at Δt = 0.01.
    EXPECT_EQ(p.warmup_steps, run.spec.scene.gamma_dot == 1e-3 ? 100000u : 50000u);
    EXPECT_EQ(p.measure_steps, 10000u);
    EXPECT_EQ(p.sample_interval, 20u);
    EXPECT_EQ(p.gr_interval, 10u);  // the default: g(r) recorded unless record.gr = false
    EXPECT_TRUE(run.spec.record.collisions);
    EXPECT_FALSE(run.spec.record.samples);
    EXPECT_TRUE(run.spec.record.pair_distribution);
    EXPECT_EQ(run.checkpoint_seconds, 120.0);
    EXPECT_EQ(run.steps(), p.warmup_steps + p.measure_steps);
    EXPECT_EQ(run.particle_steps(),
              static_cast<double>(run.particle_count()) * static_cast<double>(run.steps()));
  }
}

TEST(CampaignExpansion, AppliesOverridesWhereTheirConditionHolds) {
  const Campaign c = parse(kSmall);
  for (const auto& run : c.runs) {
    if (run.spec.scene.nu == 0.3) {
      EXPECT_EQ(run.spec.scene.box, 60.0);
      EXPECT_EQ(run.overrides, std::vector<std::size_t>{1});
    } else {
      EXPECT_EQ(run.spec.scene.box, 40.0);
      EXPECT_TRUE(run.overrides.empty());
    }
  }
}

TEST(CampaignExpansion, TauScaledIsStoredAsTauWithItsFormKept) {
  const Campaign c = parse(kSmall);
  for (const auto& run : c.runs) {
    EXPECT_EQ(run.spec.torque_form, schema::TorqueForm::tau_scaled);
    const double gd = run.spec.scene.gamma_dot;
    const double ts = run.spec.tau_scaled();
    EXPECT_TRUE(std::abs(ts - 0) < 1e-12 || std::abs(ts - 1) < 1e-12 || std::abs(ts - 2.5) < 1e-12)
        << ts;
    EXPECT_NEAR(run.spec.scene.tau, ts * gd * gd, 1e-15 * gd * gd);
  }
}

TEST(CampaignExpansion, TauIsKeptExactlyAsGiven) {
  const Campaign c = parse(R"(
[campaign]
seed = 1
[scene]
box = 20
[grid]
nu = [0.5]
mu = [0.3]
gamma_dot = [1e-3]
tau = [0, 3e-6]
)");
  ASSERT_EQ(c.runs.size(), 2u);
  EXPECT_EQ(c.runs[0].spec.torque_form, schema::TorqueForm::tau);
  EXPECT_EQ(c.runs[0].spec.scene.tau, 0.0);
  EXPECT_EQ(c.runs[1].spec.scene.tau, 3e-6);
  EXPECT_EQ(c.name, "test") << "the name defaults to the file's stem";
}

TEST(CampaignExpansion, ReplicaSeedsDependOnTheCampaignSeedAndReplicaOnly) {
  const Campaign c = parse(kSmall);
  for (const auto& run : c.runs) {
    EXPECT_EQ(run.spec.scene.seed, run_seed(7, run.spec.replica));
  }
  EXPECT_NE(run_seed(7, 0), run_seed(7, 1));
  EXPECT_NE(run_seed(7, 0), run_seed(8, 0));
  EXPECT_EQ(run_seed(7, 1), run_seed(7, 1));
}

TEST(CampaignExpansion, RangesGiveRoundValuesAndLogRangesAreGeometric) {
  const Campaign c = parse(R"(
[campaign]
seed = 1
[scene]
box = 30
[grid]
nu = { from = 0.1, to = 0.8, count = 8 }
mu = [0.3]
gamma_dot = { from = 1e-4, to = 1e-2, count = 3, log = true }
)");
  ASSERT_EQ(c.runs.size(), 24u);
  std::set<double> nu, gamma_dot;
  for (const auto& run : c.runs) {
    nu.insert(run.spec.scene.nu);
    gamma_dot.insert(run.spec.scene.gamma_dot);
  }
  EXPECT_EQ(nu, (std::set<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}));
  EXPECT_EQ(gamma_dot, (std::set<double>{1e-4, 1e-3, 1e-2}));
}

TEST(CampaignExpansion, GridBlocksAreUnitedAndRepeatedRunsListedOnce) {
  const Campaign c = parse(R"(
[campaign]
seed = 3
[scene]
box = 30
mu = 0.3
gamma_dot = 1e-3

[[grid]]
name = "sweep"
nu = [0.2, 0.4]
tau_scaled = [0, 1]

[[grid]]
name = "dense"
nu = [0.4, 0.8]
tau_scaled = [0]
)");
  EXPECT_EQ(c.grids, (std::vector<std::string>{"sweep", "dense"}));
  ASSERT_EQ(c.runs.size(), 4u + 1u) << "(0.4, 0) is in both blocks: one run";
  EXPECT_EQ(c.runs.back().grid, "dense");
  EXPECT_EQ(c.runs.back().spec.scene.nu, 0.8);
  EXPECT_EQ(c.runs.back().spec.scene.mu, 0.3) << "mu comes from [scene]";
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_TRUE(contains(c.warnings.back(), "1 grid point(s) repeat a run")) << c.warnings.back();
}

TEST(CampaignExpansion, OverridesMatchListsRangesAndGridNamesInFileOrder) {
  const Campaign c = parse(R"(
[campaign]
seed = 3
replicas = 1
[scene]
box = 30
measure_strain = 4
gamma_dot = 1e-3

[[grid]]
name = "a"
nu = [0.2, 0.4, 0.6]
mu = [0.3, 0.8]

[[grid]]
name = "b"
nu = [0.5]
mu = [0.3]

[[override]]
where = { nu = { min = 0.3, max = 0.6 }, mu = [0.8, 0.9] }
set = { measure_time = 500.0, replicas = 2 }

[[override]]
where = { grid = "b" }
set = { box = 50, record = { samples = true } }

[[override]]
where = { nu = 0.6 }
set = { measure_time = 300.0 }
)");
  std::size_t count = 0;
  for (const auto& run : c.runs) {
    const auto& s = run.spec.scene;
    const auto& p = run.spec.protocol;
    if (run.grid == "a" && s.nu >= 0.3 && s.mu == 0.8) {
      // The time window replaces the scene's strain window; override 3 wins at nu = 0.6.
      EXPECT_EQ(p.measure_steps, s.nu == 0.6 ? 30000u : 50000u);
      EXPECT_LT(run.spec.replica, 2u);
    } else if (run.grid == "b") {
      EXPECT_EQ(s.box, 50.0);
      EXPECT_TRUE(run.spec.record.samples);
      EXPECT_EQ(run.overrides, std::vector<std::size_t>{2});
    } else if (s.nu == 0.6) {
      EXPECT_EQ(p.measure_steps, 30000u);
    } else {
      EXPECT_EQ(p.measure_steps, 400000u);  // strain 4 at γ̇ Δt = 1e-5
      EXPECT_EQ(s.box, 30.0);
      EXPECT_FALSE(run.spec.record.samples);
    }
    ++count;
  }
  // a: 6 points, of which (0.4, 0.8), (0.6, 0.8) have 2 replicas; b: 1.
  EXPECT_EQ(count, 6u + 2u + 1u);
}

TEST(CampaignExpansion, DefaultsFillEverythingTheFileLeavesOut) {
  const Campaign c = parse(R"(
[campaign]
seed = 1
[scene]
box = 20
[grid]
nu = 0.5
mu = 0.3
gamma_dot = 1e-2
)");
  ASSERT_EQ(c.runs.size(), 1u);
  const auto& run = c.runs[0];
  EXPECT_EQ(run.spec.scene.tau, 0.0);
  EXPECT_EQ(run.spec.scene.dt, 0.01);
  EXPECT_EQ(run.spec.scene.friction, engine::FrictionRule::capped);
  EXPECT_EQ(run.spec.protocol.warmup_steps, 20000u);   // strain 2
  EXPECT_EQ(run.spec.protocol.measure_steps, 50000u);  // strain 5
  EXPECT_EQ(run.spec.protocol.sample_interval, 50u);
  EXPECT_EQ(run.spec.protocol.overlap_limit, 0.25);
  EXPECT_FALSE(run.spec.record.collisions);
  EXPECT_EQ(run.checkpoint_seconds, 600.0);
}

TEST(CampaignExpansion, GrOffRecordsNoPairDistribution) {
  const Campaign c = parse(R"(
[campaign]
seed = 1
[scene]
box = 20
friction = "sign"
record = { gr = false }
[grid]
nu = [0.5]
mu = [0.3]
gamma_dot = [1e-2]
)");
  ASSERT_EQ(c.runs.size(), 1u);
  EXPECT_FALSE(c.runs[0].spec.record.pair_distribution);
  EXPECT_EQ(c.runs[0].spec.protocol.gr_interval, 0u);
  EXPECT_EQ(c.runs[0].spec.scene.friction, engine::FrictionRule::sign);
}

TEST(CampaignExpansion, MeasurementOptionsDefaultToTheEnginesAndCanBeSet) {
  const Campaign c = parse(R"(
[campaign]
seed = 1
[scene]
box = 20
g0_fit_width = 0.2
profile_bin_width = 4
[grid]
nu = [0.3, 0.5]
mu = [0.3]
gamma_dot = [1e-2]
[[override]]
where = { nu = 0.5 }
set = { gr_range = 6.0, gr_bin_width = 0.02 }
)");
  ASSERT_EQ(c.runs.size(), 2u);
  const engine::MeasurementOptions defaults;
  const auto& a = c.runs[0].spec.measurement;
  const auto& b = c.runs[1].spec.measurement;
  EXPECT_EQ(a.g0_fit_width, 0.2);
  EXPECT_EQ(a.profile_bin_width, 4.0);
  EXPECT_EQ(a.gr_range, defaults.gr_range);
  EXPECT_EQ(a.gr_bin_width, defaults.gr_bin_width);
  EXPECT_EQ(b.gr_range, 6.0);
  EXPECT_EQ(b.gr_bin_width, 0.02);
  EXPECT_EQ(b.g0_fit_width, 0.2);
}

TEST(CampaignExpansion, RunsAreOrderedByGridThenParameters) {
  const Campaign c = parse(kSmall);
  for (std::size_t i = 1; i < c.runs.size(); ++i) {
    const auto& a = c.runs[i - 1].spec;
    const auto& b = c.runs[i].spec;
    EXPECT_LE(std::make_tuple(a.scene.nu, a.scene.mu, a.scene.gamma_dot, a.scene.tau, a.replica),
              std::make_tuple(b.scene.nu, b.scene.mu, b.scene.gamma_dot, b.scene.tau, b.replica));
  }
}

// A condition on one form of a window sees no value when [scene] gives the other form: with the
// warm-up as a time, `where = { warmup_strain = 2.0 }` (the registry's default strain) matches
// no grid point (an error, as every override that changes nothing), one on the time matches.
TEST(CampaignExpansion, AWhereOnTheOtherFormOfAGivenWindowMatchesNothing) {
  const std::string head = R"(
[campaign]
seed = 3
[scene]
box = 30
warmup_time = 500
[grid]
nu = [0.5]
gamma_dot = 1e-2
[[override]]
)";
  const auto errors = errors_of(head + "where = { warmup_strain = 2.0 }\nset = { box = 40 }\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(contains(errors[0].message, "matches no grid point")) << errors[0].message;
  const Campaign time = parse(head + "where = { warmup_time = 500 }\nset = { box = 40 }\n");
  ASSERT_EQ(time.runs.size(), 1u);
  EXPECT_EQ(time.runs[0].spec.scene.box, 40.0);
}

// A table-valued axis (the sizes) is matched by value, whichever spelling the `where` uses: the
// text of docs/campaigns.md or a TOML table with its keys in another order.
TEST(CampaignExpansion, AWhereOnTheSizesMatchesTheValueInAnySpelling) {
  for (const char* where : {R"("bidisperse,ratio=1.4,fraction=0.5")",
                            R"({ ratio = 1.4, kind = "bidisperse", fraction = 0.5 })"}) {
    const Campaign c = parse(std::string(R"(
[campaign]
seed = 3
[scene]
box = 30
[grid]
nu = [0.5]
size_distribution = [{ kind = "bidisperse", ratio = 1.4, fraction = 0.5 }, { kind = "monodisperse" }]
[[override]]
where = { size_distribution = )") +
                             where + R"( }
set = { box = 40 }
)");
    ASSERT_EQ(c.runs.size(), 2u) << where;
    for (const auto& run : c.runs)
      EXPECT_EQ(run.spec.scene.box, run.spec.scene.sizes.monodisperse() ? 30.0 : 40.0) << where;
  }
}

TEST(CampaignExpansion, EverySceneParameterIsAGridAxisAndAWhereKey) {
  const Campaign c = parse(R"(
[campaign]
seed = 3
[scene]
box = 30
[grid]
restitution = [1.0, 0.9]
nu = [0.3, 0.5]
friction = ["sign", "capped"]
dt = { from = 0.01, to = 0.02, count = 2 }
sample_interval = [20]
[[override]]
where = { restitution = 0.9, friction = "sign", dt = { min = 0.015 } }
set = { box = 40 }
)");
  EXPECT_EQ(c.other_axes,
            (std::vector<std::string>{"dt", "restitution", "friction", "sample_interval"}));
  ASSERT_EQ(c.runs.size(), 16u);
  std::set<std::string> ids;
  std::size_t wide = 0;
  for (const auto& run : c.runs) {
    ids.insert(run.id());
    EXPECT_EQ(run.spec.protocol.sample_interval, 20u);
    const auto& s = run.spec.scene;
    const bool matched =
        s.restitution == 0.9 && s.friction == engine::FrictionRule::sign && s.dt == 0.02;
    EXPECT_EQ(s.box, matched ? 40.0 : 30.0);
    wide += matched ? 1 : 0;
    EXPECT_EQ(run.overrides.size(), matched ? 1u : 0u);
  }
  EXPECT_EQ(ids.size(), 16u);  // e, the friction rule and Δt are in the identity
  EXPECT_EQ(wide, 2u);         // both ν
  // The grid's order: ν first, then the other axes in the registry's order (dt, e, friction),
  // each by value, whatever the file's order.
  const auto& first = c.runs[0].spec.scene;
  EXPECT_EQ(first.nu, 0.3);
  EXPECT_EQ(first.dt, 0.01);
  EXPECT_EQ(first.restitution, 0.9);
  EXPECT_EQ(first.friction, engine::FrictionRule::capped);
  EXPECT_EQ(c.runs[1].spec.scene.friction, engine::FrictionRule::sign);
  EXPECT_EQ(c.runs[2].spec.scene.restitution, 1.0);
  EXPECT_EQ(c.runs[4].spec.scene.dt, 0.02);
  EXPECT_EQ(c.runs[8].spec.scene.nu, 0.5);
  // e = 1 is the default and stays out of the identity: the same run as without the axis.
  const Campaign plain = parse(R"(
[campaign]
seed = 3
[scene]
box = 30
dt = 0.01
friction = "capped"
sample_interval = 20
[grid]
nu = [0.3]
)");
  ASSERT_EQ(plain.runs.size(), 1u);
  EXPECT_EQ(plain.runs[0].id(), c.runs[2].id());
}

TEST(CampaignExpansion, TheParametersThatVaryAreNamedInTheRunLogs) {
  const Campaign c = parse(R"(
[campaign]
seed = 3
[scene]
box = 30
[grid]
nu = [0.3, 0.5]
restitution = [0.9, 1.0]
[[override]]
where = { nu = 0.5 }
set = { dt = 0.005 }
)");
  const auto varying = varying_parameters(c);
  ASSERT_EQ(varying.size(), 2u);  // ν is a fixed column; Δt varies through the override
  EXPECT_EQ(varying[0]->name, "dt");
  EXPECT_EQ(varying[1]->name, "restitution");
  EXPECT_EQ(describe(c.runs[0], varying),
            "nu = 0.3, mu = 0.3, gamma_dot = 0.001, tau = 0, L = 30, dt = 0.01, restitution = "
            "0.9, replica 0");
  EXPECT_TRUE(varying_parameters(parse(kSmall)).empty());
}

TEST(Suggestions, NearestNameCatchesTyposButNotUnrelatedWords) {
  const std::vector<std::string> keys = {"box", "dt", "gamma_dot", "warmup_strain", "warmup_time"};
  EXPECT_EQ(nearest_name("boxx", keys), "box");
  EXPECT_EQ(nearest_name("gama_dot", keys), "gamma_dot");
  EXPECT_EQ(nearest_name("warmup", keys), "warmup_strain");
  EXPECT_EQ(nearest_name("L", keys), "");
  EXPECT_EQ(nearest_name("temperature", keys), "");
  EXPECT_EQ(levenshtein("kitten", "sitting"), 3u);
  EXPECT_EQ(levenshtein("", "abc"), 3u);
}

}  // namespace
}  // namespace spinshear::runner
