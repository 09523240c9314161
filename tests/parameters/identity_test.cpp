// Run identity: a run's id is the hash of its canonical parameters, so what does not change a
// run's results (the campaign's name, the order of the file, the checkpoint interval) leaves its
// id alone, and a physical change changes exactly the runs it touches.
#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>

#include "support/campaigns.hpp"

namespace spinshear::runner {
namespace {

using test_support::ids_of;
using test_support::parse;

const std::string kBase = R"(
[campaign]
name = "study"
description = "first version"
seed = 11
replicas = 2

[scene]
box = 30
measure_strain = 3
checkpoint_seconds = 600

[grid]
nu = [0.1, 0.5, 0.7]
mu = [0.3, 0.8]
gamma_dot = [1e-3]
tau_scaled = [0, 2, 4]

[[override]]
where = { nu = 0.1 }
set = { box = 60 }
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::set<std::string> difference(const std::set<std::string>& a, const std::set<std::string>& b) {
  std::set<std::string> d;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::inserter(d, d.begin()));
  return d;
}

std::set<std::string> ids_where(const Campaign& c, bool (*predicate)(const PlannedRun&)) {
  std::set<std::string> ids;
  for (const auto& run : c.runs)
    if (predicate(run)) ids.insert(run.id());
  return ids;
}

TEST(RunIdentity, IdsAreDistinctWithinACampaign) {
  const Campaign c = parse(kBase);
  EXPECT_EQ(ids_of(c).size(), c.runs.size());
  EXPECT_EQ(c.runs.size(), 3u * 2u * 3u * 2u);
}

TEST(RunIdentity, RenamingTheCampaignOrEditingItsDescriptionChangesNoId) {
  const auto before = ids_of(parse(kBase));
  const auto renamed = replaced(replaced(kBase, "name = \"study\"", "name = \"study-v2\""),
                                "first version", "second version, renamed");
  EXPECT_EQ(ids_of(parse(renamed)), before);
}

TEST(RunIdentity, ReorderingAxesListsAndTablesChangesNoId) {
  const auto before = ids_of(parse(kBase));
  const std::string reordered = R"(
[[override]]
set = { box = 60 }
where = { nu = 0.1 }

[grid]
tau_scaled = [4, 0, 2]
gamma_dot = [1e-3]
mu = [0.8, 0.3]
nu = [0.7, 0.1, 0.5]

[scene]
checkpoint_seconds = 600
measure_strain = 3
box = 30

[campaign]
replicas = 2
seed = 11
name = "study"
)";
  const Campaign c = parse(reordered);
  EXPECT_EQ(ids_of(c), before);
  // The listing order does not follow the file either.
  const Campaign base = parse(kBase);
  ASSERT_EQ(c.runs.size(), base.runs.size());
  for (std::size_t i = 0; i < c.runs.size(); ++i) EXPECT_EQ(c.runs[i].id(), base.runs[i].id());
}

TEST(RunIdentity, ARangeAndTheListOfItsValuesAreTheSameRuns) {
  const auto before = ids_of(parse(kBase));
  const auto ranged =
      replaced(kBase, "tau_scaled = [0, 2, 4]", "tau_scaled = { from = 0, to = 4, count = 3 }");
  EXPECT_EQ(ids_of(parse(ranged)), before);
}

TEST(RunIdentity, TheSameTorqueGivenAsTauOrAsTauScaledIsTheSameRun) {
  const auto scaled = parse(replaced(kBase, "tau_scaled = [0, 2, 4]", "tau_scaled = [2]"));
  const auto direct = parse(replaced(kBase, "tau_scaled = [0, 2, 4]", "tau = [2e-6]"));
  EXPECT_EQ(ids_of(scaled), ids_of(direct));
}

TEST(RunIdentity, TheCheckpointIntervalIsNotPartOfTheIdentity) {
  const auto before = ids_of(parse(kBase));
  EXPECT_EQ(ids_of(parse(replaced(kBase, "checkpoint_seconds = 600", "checkpoint_seconds = 60"))),
            before);
}

TEST(RunIdentity, ChangingAnOverriddenBoxChangesExactlyThoseRuns) {
  const Campaign base = parse(kBase);
  const Campaign changed = parse(replaced(kBase, "set = { box = 60 }", "set = { box = 80 }"));
  auto dilute = [](const PlannedRun& r) { return r.spec.scene.nu == 0.1; };
  auto dense = [](const PlannedRun& r) { return r.spec.scene.nu != 0.1; };
  EXPECT_EQ(ids_where(changed, dense), ids_where(base, dense));
  const auto gone = difference(ids_of(base), ids_of(changed));
  EXPECT_EQ(gone, ids_where(base, dilute));
  EXPECT_EQ(gone.size(), 2u * 3u * 2u);
  EXPECT_TRUE(difference(ids_where(changed, dilute), ids_where(base, dilute)).size() ==
              gone.size());
}

TEST(RunIdentity, ChangingOneGridValueChangesExactlyTheRunsAtThatValue) {
  const Campaign base = parse(kBase);
  const Campaign changed = parse(replaced(kBase, "mu = [0.3, 0.8]", "mu = [0.3, 0.9]"));
  auto at_08 = [](const PlannedRun& r) { return r.spec.scene.mu == 0.8; };
  auto at_03 = [](const PlannedRun& r) { return r.spec.scene.mu == 0.3; };
  EXPECT_EQ(ids_where(changed, at_03), ids_where(base, at_03));
  EXPECT_EQ(difference(ids_of(base), ids_of(changed)), ids_where(base, at_08));
}

TEST(RunIdentity, AddingAGridValueOnlyAddsRuns) {
  const Campaign base = parse(kBase);
  const Campaign grown =
      parse(replaced(kBase, "tau_scaled = [0, 2, 4]", "tau_scaled = [0, 2, 4, 6]"));
  EXPECT_TRUE(difference(ids_of(base), ids_of(grown)).empty());
  EXPECT_EQ(grown.runs.size(), base.runs.size() + 3u * 2u * 2u);
}

TEST(RunIdentity, ChangingTheSeedChangesEveryRunAndALongerWindowNone) {
  const auto before = ids_of(parse(kBase));
  const auto reseeded = ids_of(parse(replaced(kBase, "seed = 11", "seed = 12")));
  EXPECT_EQ(difference(before, reseeded), before);
  // A longer window, a cap and a target grow the same runs (identity version 2).
  const auto longer = ids_of(parse(replaced(
      kBase, "measure_strain = 3",
      "measure_strain = 4\nmax_measure_strain = 8\ntarget_error = { sigma_plus = 0.02 }")));
  EXPECT_EQ(longer, before);
}

TEST(RunIdentity, MoreReplicasKeepTheExistingOnes) {
  const auto before = ids_of(parse(kBase));
  const auto more = ids_of(parse(replaced(kBase, "replicas = 2", "replicas = 3")));
  EXPECT_TRUE(difference(before, more).empty());
  EXPECT_EQ(more.size(), before.size() * 3 / 2);
}

}  // namespace
}  // namespace spinshear::runner
