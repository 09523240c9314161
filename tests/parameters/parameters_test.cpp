// The parameter registry (schema/parameters.hpp) against everything that must agree with it:
// the canonical text of stored runs, the runs table, the options of `simulate`, the keys of a
// campaign file, the JSON of `simulate` and the key table of docs/campaigns.md. And: a list of
// bad values refused by `simulate` and by a campaign file with the same message.
#include "spinshear/schema/parameters.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "spinshear/schema/store.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using schema::find_parameter;
using schema::Parameter;
using schema::parameters;
using test_support::contains;
using test_support::read_text;
using test_support::run_spinshear;

TEST(ParameterRegistry, TheCanonicalTextOfTheDefaultRunIsTheOneStoresHoldToday) {
  // Written out by hand from the format every store and run id uses: a change here changes
  // every run id. Identity version 2 leaves the window's length out (a longer window is the
  // same run grown); version 1, which older stores hold, had the line measure_steps=N.
  const schema::ResolvedRun run = schema::resolve({});
  const std::string physics =
      "box=200\ndt=0.01\nfriction=capped\ng0_fit_width=0.10000000000000001\n"
      "gamma_dot=0.001\ngr_bin_width=0.01\ngr_interval=10\ngr_range=4\n"
      "mu=0.29999999999999999\nnu=0.69999999999999996\n"
      "overlap_limit=0.25\nprofile_bin_width=5\nrecord_collisions=0\nrecord_samples=0\n"
      "replica=0\nsample_interval=50\nseed=1\ntau=0\nvelocity_noise=0.001\n"
      "warmup_steps=200000\n";
  EXPECT_EQ(run.spec.canonical(), physics);
  EXPECT_EQ(run.spec.id(), schema::identity_hash(physics));
  std::string legacy = physics;
  legacy.insert(legacy.find("mu="), "measure_steps=500000\n");
  EXPECT_EQ(run.spec.legacy_canonical(), legacy);
  EXPECT_EQ(run.spec.legacy_id(), "21fae9e8822aafb1");
  // The window, its target and its cap are not identity.
  const schema::ResolvedRun targeted = schema::resolve(
      {{"measure_strain", 2.0}, {"max_measure_strain", 9.0}, {"target_error", "Phi=0.03"}});
  EXPECT_EQ(targeted.spec.id(), run.spec.id());
  schema::GivenValues no_gr{{"record.gr", false}};
  const std::string without_gr = schema::resolve(no_gr).spec.canonical();
  EXPECT_FALSE(contains(without_gr, "gr_range=")) << without_gr;
  EXPECT_TRUE(contains(without_gr, "gr_interval=0\n")) << without_gr;
}

TEST(ParameterRegistry, ANewIdentityParameterIsLeftOutAtItsDefault) {
  // The identity keys every stored run has; a parameter added later must set omit_at_default,
  // so that the runs stored before it keep their ids.
  const std::set<std::string> keys_of_2026 = {"box",
                                              "dt",
                                              "friction",
                                              "g0_fit_width",
                                              "gamma_dot",
                                              "gr_bin_width",
                                              "gr_interval",
                                              "gr_range",
                                              "measure_steps",
                                              "mu",
                                              "nu",
                                              "overlap_limit",
                                              "profile_bin_width",
                                              "record_collisions",
                                              "record_samples",
                                              "replica",
                                              "sample_interval",
                                              "seed",
                                              "tau",
                                              "velocity_noise",
                                              "warmup_steps"};
  for (const auto& p : parameters()) {
    if (p.identity_key.empty()) continue;
    if (keys_of_2026.contains(p.identity_key))
      EXPECT_FALSE(p.omit_at_default) << p.name;
    else
      EXPECT_TRUE(p.omit_at_default) << p.name << " is new: set omit_at_default";
  }
}

// Left out (the default), the collisions' energy books make another run (its store holds NULL
// works), but one of the same state; the run with them keeps the id it had while they were the
// default, and is the run without them booked; with no collisions recorded there is nothing to
// leave out.
TEST(ParameterRegistry, CollisionsWithoutTheirBooksAreAnotherRunOfTheSameState) {
  const schema::GivenValues recorded{{"record.collisions", true}};
  schema::GivenValues booked = recorded;
  booked["record.collision_books"] = true;
  const schema::ResolvedRun with = schema::resolve(booked), without = schema::resolve(recorded);
  EXPECT_FALSE(without.spec.record.collision_books);
  EXPECT_FALSE(contains(with.spec.canonical(), "collision_books")) << with.spec.canonical();
  EXPECT_TRUE(contains(without.spec.canonical(), "collision_books=0\n"))
      << without.spec.canonical();
  EXPECT_NE(with.spec.id(), without.spec.id());
  ASSERT_TRUE(without.spec.booked().has_value());
  EXPECT_EQ(without.spec.booked()->id(), with.spec.id());
  EXPECT_FALSE(with.spec.booked().has_value());
  EXPECT_TRUE(find_parameter("record.collision_books")->state_neutral);
  schema::GivenValues nothing_recorded{{"record.collision_books", true}};
  EXPECT_EQ(schema::resolve(nothing_recorded).spec.id(), schema::resolve({}).spec.id());
  EXPECT_FALSE(schema::resolve({}).spec.booked().has_value());
}

TEST(ParameterRegistry, EveryEntryIsComplete) {
  std::set<std::string> names, options;
  for (const auto& p : parameters()) {
    EXPECT_TRUE(names.insert(p.name).second) << p.name << " twice";
    EXPECT_FALSE(p.help.empty()) << p.name;
    EXPECT_TRUE(p.option.starts_with("--")) << p.name;
    EXPECT_TRUE(static_cast<bool>(p.apply)) << p.name;
    if (!p.identity_key.empty()) {
      EXPECT_TRUE(static_cast<bool>(p.identity_text)) << p.name;
    }
    if (!p.column.empty() || !p.json_key.empty()) {
      EXPECT_TRUE(static_cast<bool>(p.stored)) << p.name;
    }
    if (!std::holds_alternative<std::monostate>(p.default_value)) {
      EXPECT_NO_THROW(schema::check_value(p, p.default_value)) << p.name;
    }
    if (p.option != "--record") {
      EXPECT_TRUE(options.insert(p.option).second) << p.option;
    }
  }
}

TEST(ParameterRegistry, ColumnsAreThoseOfTheRunsTable) {
  test_support::TempDir dir;
  schema::Store store(dir / "x.sqlite");
  schema::Statement info = store.prepare("SELECT name, type FROM pragma_table_info('runs')");
  std::map<std::string, std::string> table;
  while (info.step()) table[info.column_text(0)] = info.column_text(1);
  // The bookkeeping columns, written by run_store.cpp itself.
  std::set<std::string> unclaimed = {"run",
                                     "run_id",
                                     "canonical",
                                     "N",
                                     "nu",
                                     "torque_given_as",
                                     "status",
                                     "error",
                                     "code_version",
                                     "host",
                                     "started_at",
                                     "finished_at",
                                     "sessions",
                                     "steps",
                                     "wall_seconds",
                                     "particle_steps_per_second",
                                     "neighbour_builds",
                                     "target_met",
                                     "cpu_seconds",
                                     "warmup_auto"};
  for (const auto& p : parameters()) {
    if (p.column.empty()) continue;
    ASSERT_TRUE(table.contains(p.column)) << p.name << ": no column " << p.column;
    const char* type = p.column_type == schema::ColumnType::real      ? "REAL"
                       : p.column_type == schema::ColumnType::integer ? "INTEGER"
                                                                      : "TEXT";
    EXPECT_EQ(table[p.column], type) << p.column;
    unclaimed.insert(p.column);
  }
  for (const auto& [column, type] : table)
    EXPECT_TRUE(unclaimed.contains(column)) << "no parameter and no bookkeeping for " << column;
}

TEST(ParameterRegistry, TheKeyTableOfTheCampaignDocIsTheRegistry) {
  const std::string doc = read_text(SPINSHEAR_CAMPAIGNS_DOC);
  const std::string table = schema::parameter_table_markdown();
  EXPECT_TRUE(contains(doc, table))
      << "docs/campaigns.md must hold the registry's table; paste this:\n"
      << table;
}

TEST(ParameterRegistry, SimulateHasAnOptionForEveryParameterAndAcceptsTheOldSpellings) {
  test_support::TempDir dir;
  const auto help = run_spinshear({"simulate", "--help"}, dir.path());
  ASSERT_EQ(help.exit_code, 0) << help.err;
  for (const auto& p : parameters()) {
    EXPECT_TRUE(contains(help.out, p.option)) << p.option;
    for (const auto& alias : p.aliases) EXPECT_TRUE(contains(help.out, alias)) << alias;
  }
}

TEST(ParameterRegistry, ACampaignAcceptsEveryParameterAtItsDefaultAndGivesTheRunOfSimulate) {
  std::string scene, record;
  for (const auto& p : parameters()) {
    if (p.scope != schema::ParameterScope::everywhere || p.axis) continue;
    if (std::holds_alternative<std::monostate>(p.default_value)) continue;
    const std::string key = p.name.starts_with("record.") ? p.name.substr(7) : p.name;
    std::string value = schema::to_text(p.default_value);
    if (p.type == schema::ParameterType::choice)
      value = "\"" + value.substr(1, value.size() - 2) + "\"";
    (p.name.starts_with("record.") ? record : scene) += key + " = " + value + "\n";
  }
  const Campaign c =
      test_support::parse("[campaign]\nseed = 7\n[scene]\n" + scene + "record = { " + [&] {
        std::string inline_table = record;
        for (auto& ch : inline_table)
          if (ch == '\n') ch = ',';
        inline_table.pop_back();
        return inline_table;
      }() + " }\n[grid]\nnu = [0.7]\n");
  ASSERT_EQ(c.runs.size(), 1u);
  schema::GivenValues given{{"seed", run_seed(7, 0)}};
  EXPECT_EQ(c.runs[0].spec.canonical(), schema::resolve(given).spec.canonical());
  // And without any [scene]: the same defaults.
  const Campaign bare = test_support::parse("[campaign]\nseed = 7\n[grid]\nnu = [0.7]\n");
  EXPECT_EQ(bare.runs[0].id(), c.runs[0].id());
}

TEST(ParameterRegistry, TheJsonOfSimulateHasEveryJsonKey) {
  test_support::TempDir dir;
  const auto r = run_spinshear(
      {"simulate", "--quiet", "--json", "--box", "10", "--gamma-dot", "0.05", "--warmup-strain",
       "0.05", "--measure-strain", "0.1", "--sample-interval", "5", "--target-error",
       "sigma_plus=0.5", "--max-measure-strain", "0.1"},  // the target's keys come with one
      dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& p : parameters())
    if (!p.json_key.empty()) {
      EXPECT_TRUE(j.contains(p.json_key)) << p.json_key;
    }
  EXPECT_EQ(j["box"].get<double>(), 10.0);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 1u);
  EXPECT_EQ(j["friction"].get<std::string>(), "capped");
}

// One bad setting: the parameters it sets, as `simulate` takes them and as TOML.
struct BadCase {
  std::vector<std::pair<std::string, std::string>> cli;   // parameter name, text
  std::vector<std::pair<std::string, std::string>> toml;  // campaign key, TOML value
  std::string expected;                                   // part of the message both must give
};

std::vector<BadCase> bad_cases() {
  auto one = [](const std::string& name, const std::string& text, const std::string& toml,
                const std::string& expected) {
    return BadCase{{{name, text}}, {{name, toml}}, expected};
  };
  return {
      one("nu", "1.2", "1.2", "nu must be in (0, 0.9069), got 1.2"),
      one("nu", "nan", "nan", "nu must be in (0, 0.9069), got nan"),
      one("mu", "-0.1", "-0.1", "mu must be >= 0, got -0.1"),
      one("gamma_dot", "-1", "-1", "gamma_dot must be >= 0 [1/t_col], got -1"),
      one("tau", "inf", "inf", "tau must be a finite number [1/t_col^2], got inf"),
      one("box", "5", "5", "box must be >= 8 [a], got 5"),
      one("dt", "0.3", "0.3", "dt must be in (0, 0.2) [t_col], got 0.3"),
      one("dt", "-inf", "-inf", "dt must be in (0, 0.2) [t_col], got -inf"),
      one("friction", "static", "\"static\"", "friction must be 'capped' or 'sign', got 'static'"),
      one("velocity_noise", "-1", "-1", "velocity_noise must be >= 0 [a/t_col], got -1"),
      one("warmup_time", "-5", "-5", "warmup_time must be >= 0 [t_col], got -5"),
      one("warmup_time", "nan", "nan", "warmup_time must be >= 0 [t_col], got nan"),
      one("measure_time", "0", "0", "measure_time must be > 0 [t_col], got 0"),
      one("measure_strain", "1e16", "1e16",
          "measure_strain = 1e+16 is 1e+21 steps of dt = 0.01: a window must fit in 2^62"),
      one("sample_interval", "0", "0", "sample_interval must be an integer >= 1 [steps], got 0"),
      one("gr_interval", "0", "0", "gr_interval must be an integer >= 1 [samples], got 0"),
      one("overlap_limit", "1", "1", "overlap_limit must be in (0, 1) [a], got 1"),
      one("gr_range", "2", "2", "gr_range must be > 2 [a], got 2"),
      one("gr_bin_width", "0", "0", "gr_bin_width must be > 0 [a], got 0"),
      one("g0_fit_width", "0.001", "0.001", "g0_fit_width must be in [gr_bin_width"),
      one("profile_bin_width", "50", "50", "profile_bin_width must be in (0, L]"),
      one("checkpoint_seconds", "-1", "-1", "checkpoint_seconds must be >= 0 [s], got -1"),
      BadCase{
          {{"gamma_dot", "0"}, {"tau_scaled", "2"}},
          {{"gamma_dot", "0"}, {"tau_scaled", "2"}, {"warmup_time", "1"}, {"measure_time", "1"}},
          "tau_scaled = tau/gamma_dot^2 needs gamma_dot > 0, got gamma_dot = 0"},
      BadCase{{{"gamma_dot", "0"}},
              {{"gamma_dot", "0"}},
              "warmup_strain is given as a strain but gamma_dot = 0: give it as a time"},
      BadCase{{{"dt", "1e-300"}},
              {{"dt", "1e-300"}},
              "warmup_strain = 2 is 2e+303 steps of dt = 1e-300: a window must fit in 2^62"},
      one("warmup_strain", "often", "\"often\"",
          "warmup_strain must be >= 0, or \"auto\", got 'often'"),
      BadCase{{{"gamma_dot", "0"}, {"warmup_strain", "auto"}},
              {{"gamma_dot", "0"}, {"warmup_strain", "\"auto\""}, {"measure_time", "1"}},
              "warmup_strain = \"auto\" extends the warm-up in strain: it needs gamma_dot > 0"},
      BadCase{{{"max_warmup_strain", "9"}},
              {{"max_warmup_strain", "9"}},
              "max_warmup_strain is the cap of warmup_strain = \"auto\""},
      BadCase{{{"warmup_strain", "auto"}, {"target_error", "Phi=0.1"}, {"max_measure_strain", "9"}},
              {{"warmup_strain", "\"auto\""},
               {"target_error", "{ Phi = 0.1 }"},
               {"max_measure_strain", "9"}},
              "cannot be combined with target_error"},
      BadCase{{{"measure_time", "0.05"}, {"sample_interval", "50"}},
              {{"measure_time", "0.05"}, {"sample_interval", "50"}},
              "must hold at least one sample"},
  };
}

TEST(ParameterRegistry, SimulateAndACampaignRefuseTheSameValuesWithTheSameMessage) {
  test_support::TempDir dir;
  for (const BadCase& c : bad_cases()) {
    // A store that must stay untouched: a refused run creates no file.
    const auto db = dir / "untouched.sqlite";
    std::vector<std::string> arguments = {"simulate", "--quiet", "--db", db.string()};
    bool box = false, axis_free_nu = true;
    for (const auto& [name, text] : c.cli) {
      arguments.push_back(find_parameter(name)->option);
      arguments.push_back(text);
      box = box || name == "box";
    }
    if (!box) arguments.insert(arguments.end(), {"--box", "20"});
    const auto r = run_spinshear(arguments, dir.path());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(std::filesystem::exists(db)) << r.err;
    EXPECT_TRUE(contains(r.err, c.expected))
        << "simulate: " << r.err << "\nexpected: " << c.expected;

    std::string scene = box ? "" : "box = 20\n";
    for (const auto& [key, value] : c.toml) {
      scene += key + " = " + value + "\n";
      axis_free_nu = axis_free_nu && key != "nu";
    }
    const std::string text = "[campaign]\nseed = 1\n[scene]\n" + scene + "[grid]\n" +
                             (axis_free_nu ? "nu = [0.7]\n" : "mu = [0.3]\n");
    const auto errors = test_support::errors_of(text);
    const bool found = std::any_of(errors.begin(), errors.end(), [&](const Diagnostic& d) {
      return contains(d.message, c.expected);
    });
    std::string all;
    for (const auto& d : errors) all += d.to_string() + "\n";
    EXPECT_TRUE(found) << "campaign:\n" << text << "gave:\n" << all << "expected: " << c.expected;
  }
}

}  // namespace
}  // namespace spinshear::runner
