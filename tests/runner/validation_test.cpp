// Every kind of campaign error gives a message naming the file, line, key and what is allowed,
// and all errors of a file are reported together.
#include <gtest/gtest.h>

#include <sstream>

#include "spinshear/schema/parameters.hpp"
#include "support/campaigns.hpp"

namespace spinshear::runner {
namespace {

using test_support::contains;
using test_support::error_about;
using test_support::errors_of;

/// 1-based number of the first line of `text` containing `marker`.
std::uint32_t line_with(const std::string& text, const std::string& marker) {
  std::istringstream in(text);
  std::string line;
  for (std::uint32_t n = 1; std::getline(in, line); ++n)
    if (contains(line, marker)) return n;
  ADD_FAILURE() << "no line contains " << marker;
  return 0;
}

/// The campaign head every test shares; `scene`, `grid` and `extra` complete it.
std::string campaign(const std::string& scene, const std::string& grid,
                     const std::string& extra = "") {
  return "[campaign]\nname = \"t\"\nseed = 1\n\n[scene]\nbox = 30\n" + scene + "\n[grid]\n" + grid +
         "\n" + extra;
}

const std::string kGrid = "nu = [0.3, 0.7]\nmu = [0.3]\ngamma_dot = [1e-2]\ntau_scaled = [0, 1]\n";

void expect_located(const Diagnostic& d, const std::string& text, const std::string& marker) {
  EXPECT_EQ(d.file, "test.toml");
  EXPECT_EQ(d.line, line_with(text, marker)) << d.to_string();
  EXPECT_TRUE(contains(d.to_string(), "test.toml:" + std::to_string(d.line) + ": " + d.key + ": "))
      << d.to_string();
}

TEST(CampaignErrors, UnknownKeySuggestsTheNearestValidName) {
  const std::string text = campaign("boxx = 30\n", kGrid);
  const Diagnostic d = error_about(errors_of(text), "scene.boxx");
  expect_located(d, text, "boxx");
  EXPECT_TRUE(contains(d.message, "did you mean 'box'?")) << d.message;
  EXPECT_TRUE(contains(d.message, "allowed: ")) << d.message;
}

TEST(CampaignErrors, UnknownKeysAreFoundInEveryTable) {
  const std::string text =
      "[campaign]\nseed = 1\nreplica = 2\n[scene]\nbox = 30\nrecord = { colisions = true }\n"
      "[grid]\nnu = [0.3]\nmu = [0.3]\ngama_dot = [1e-3]\n"
      "[grids]\n"
      "[[override]]\nwhere = { nu = 0.3 }\nsett = { box = 40 }\n";
  const auto errors = errors_of(text);
  EXPECT_TRUE(
      contains(error_about(errors, "campaign.replica").message, "did you mean 'replicas'?"));
  EXPECT_TRUE(contains(error_about(errors, "scene.record.colisions").message,
                       "did you mean 'collisions'?"));
  EXPECT_TRUE(contains(error_about(errors, "grid.gama_dot").message, "did you mean 'gamma_dot'?"));
  EXPECT_TRUE(contains(error_about(errors, "grids").message, "did you mean 'grid'?"));
  EXPECT_TRUE(contains(error_about(errors, "override[1].sett").message, "did you mean 'set'?"));
  expect_located(error_about(errors, "grids"), text, "[grids]");
}

TEST(CampaignErrors, WrongTypeNamesTheExpectedTypeAndRange) {
  const std::string text = campaign("dt = \"small\"\nsample_interval = 2.5\n", kGrid);
  const auto errors = errors_of(text);
  const Diagnostic dt = error_about(errors, "scene.dt");
  expect_located(dt, text, "dt = ");
  EXPECT_TRUE(
      contains(dt.message, "expected a number (time step Δt, in (0, 0.2) [t_col]), got a string"))
      << dt.message;
  const Diagnostic si = error_about(errors, "scene.sample_interval");
  expect_located(si, text, "sample_interval");
  EXPECT_TRUE(contains(si.message, "expected an integer")) << si.message;
  EXPECT_TRUE(contains(si.message, ">= 1")) << si.message;
}

TEST(CampaignErrors, OutOfRangeGridValueNamesItsLineAndTheGridPoint) {
  const std::string text = campaign("", "nu = [0.3,\n  0.95]\nmu = [0.3]\ngamma_dot = [1e-2]\n");
  const Diagnostic d = error_about(errors_of(text), "grid.nu");
  expect_located(d, text, "0.95");
  EXPECT_TRUE(contains(d.message, "in (0, 0.9069)")) << d.message;
  EXPECT_TRUE(contains(
      d.message, "(grid point nu = 0.95, mu = 0.3, gamma_dot = 0.01, tau = 0 of grid 'grid')"))
      << d.message;
}

TEST(CampaignErrors, OutOfRangeSceneValueIsReportedOnceForAllRuns) {
  const std::string text = campaign("dt = 0.5\n", kGrid);
  const auto errors = errors_of(text);
  ASSERT_EQ(errors.size(), 1u) << errors[0].to_string();
  const Diagnostic d = error_about(errors, "scene.dt");
  expect_located(d, text, "dt = 0.5");
  EXPECT_TRUE(contains(d.message, "dt must be in (0, 0.2) [t_col], got 0.5")) << d.message;
  EXPECT_TRUE(contains(d.message, "; 3 more runs have the same error)")) << d.message;
}

TEST(CampaignErrors, OutOfRangeValueSetByAnOverrideNamesTheOverride) {
  const std::string text =
      campaign("", kGrid, "[[override]]\nwhere = { nu = 0.7 }\nset = { box = 4 }\n");
  const Diagnostic d = error_about(errors_of(text), "override[1].set.box");
  expect_located(d, text, "box = 4");
  EXPECT_TRUE(contains(d.message, ">= 8 [a]")) << d.message;
}

TEST(CampaignErrors, MeasurementOptionsOutOfRange) {
  // schema::validate stops at a run's first error, so one bad option per file here.
  const std::string fit_text = campaign("g0_fit_width = 5.0\n", kGrid);
  const Diagnostic fit = error_about(errors_of(fit_text), "scene.g0_fit_width");
  expect_located(fit, fit_text, "g0_fit_width");
  EXPECT_TRUE(contains(fit.message, "gr_range - 2a")) << fit.message;
  const std::string bins_text = campaign(
      "", kGrid, "[[override]]\nwhere = { nu = 0.7 }\nset = { profile_bin_width = 100 }\n");
  const Diagnostic bins = error_about(errors_of(bins_text), "override[1].set.profile_bin_width");
  expect_located(bins, bins_text, "profile_bin_width");
  EXPECT_TRUE(contains(bins.message, "(0, L]")) << bins.message;
}

TEST(CampaignErrors, NegativeIntegersAndRangesTheEngineDoesNotCheckAreCaught) {
  const std::string text =
      "[campaign]\nseed = -1\nreplicas = 0\n[scene]\nbox = 30\ncheckpoint_seconds = -1\n"
      "velocity_noise = -1\n[grid]\nnu = [0.3]\nmu = [0.3]\ngamma_dot = [1e-2]\n";
  const auto errors = errors_of(text);
  EXPECT_TRUE(contains(error_about(errors, "campaign.seed").message, ">= 0"));
  EXPECT_TRUE(contains(error_about(errors, "campaign.replicas").message, ">= 1"));
  EXPECT_TRUE(contains(error_about(errors, "scene.checkpoint_seconds").message, ">= 0"));
  EXPECT_TRUE(contains(error_about(errors, "scene.velocity_noise").message, ">= 0"));
}

TEST(CampaignErrors, EmptyGrid) {
  {
    const std::string text = campaign("", "nu = []\nmu = [0.3]\ngamma_dot = [1e-2]\n");
    const Diagnostic d = error_about(errors_of(text), "grid.nu");
    expect_located(d, text, "nu = []");
    EXPECT_TRUE(contains(d.message, "empty grid")) << d.message;
  }
  {
    const std::string text = "[campaign]\nseed = 1\n[scene]\nbox = 30\n";
    EXPECT_TRUE(contains(error_about(errors_of(text), "grid").message, "empty grid"));
  }
  {
    const std::string text = campaign("", "");
    const Diagnostic d = error_about(errors_of(text), "grid");
    expect_located(d, text, "[grid]");
    EXPECT_TRUE(contains(d.message, "empty grid")) << d.message;
  }
  {
    const std::string text = campaign("", "nu = { from = 0.1, to = 0.5, count = 0 }\nmu = 0.3\n");
    EXPECT_TRUE(contains(error_about(errors_of(text), "grid.nu.count").message, ">= 1"));
  }
}

TEST(CampaignErrors, BothTorqueFormsAtOnce) {
  const std::string text =
      campaign("", "nu = [0.3]\nmu = [0.3]\ngamma_dot = [1e-2]\ntau = [0]\ntau_scaled = [1]\n");
  const Diagnostic d = error_about(errors_of(text), "grid.tau_scaled");
  expect_located(d, text, "tau_scaled = [1]");
  EXPECT_TRUE(contains(d.message, "as tau or as tau_scaled, not both")) << d.message;
  EXPECT_TRUE(contains(d.message, "line " + std::to_string(line_with(text, "tau = [0]"))));

  const std::string in_scene = campaign("tau = 0\ntau_scaled = 1\n", kGrid);
  EXPECT_TRUE(contains(error_about(errors_of(in_scene), "scene.tau_scaled").message, "not both"));
}

TEST(CampaignErrors, AnyAxisIsCheckedLikeTheFirstAxes) {
  {  // out of range: the line of the value and the grid point with the block's other axes
    const std::string text = campaign("", "nu = [0.3]\nrestitution = [0.9,\n  1.5]\n");
    const Diagnostic d = error_about(errors_of(text), "grid.restitution");
    expect_located(d, text, "1.5]");
    EXPECT_TRUE(contains(d.message, "restitution must be in (0, 1], got 1.5")) << d.message;
    EXPECT_TRUE(contains(d.message,
                         "(grid point nu = 0.3, mu = 0.3, gamma_dot = 0.001, tau = 0, "
                         "restitution = 1.5 of grid 'grid')"))
        << d.message;
  }
  {  // the parameter's own type and choices
    const std::string text =
        campaign("",
                 "nu = [0.3]\nfriction = [\"capped\", 2]\nsample_interval = [20, 2.5]\n"
                 "gr_interval = { from = 1, to = 5, count = 3 }\n");
    const auto errors = errors_of(text);
    EXPECT_TRUE(
        contains(error_about(errors, "grid.friction").message, "expected a string (friction rule"));
    EXPECT_TRUE(
        contains(error_about(errors, "grid.sample_interval").message, "expected an integer"));
    EXPECT_TRUE(contains(error_about(errors, "grid.gr_interval").message,
                         "give gr_interval as a list of integers"));
    const std::string choice = campaign("", "nu = [0.3]\nfriction = [\"capped\", \"sine\"]\n");
    const Diagnostic d = error_about(errors_of(choice), "grid.friction");
    EXPECT_TRUE(contains(d.message, "'capped' or 'sign'")) << d.message;
    EXPECT_TRUE(contains(d.message, "friction = 'sine' of grid 'grid'")) << d.message;
  }
  {  // one form of a window per block, as for the torque
    const std::string text =
        campaign("", "nu = [0.3]\nwarmup_strain = [1, 2]\nwarmup_time = [10]\n");
    const Diagnostic d = error_about(errors_of(text), "grid.warmup_time");
    EXPECT_TRUE(contains(d.message, "as warmup_strain or as warmup_time, not both")) << d.message;
  }
  {  // a window's length is not identity: not an axis; an unknown key lists the axes
    const std::string text = campaign("", "nu = [0.3]\nmeasure_strain = [1, 2]\nrestitutio = 1\n");
    const auto errors = errors_of(text);
    EXPECT_TRUE(contains(error_about(errors, "grid.measure_strain").message,
                         "is not part of a run's identity"));
    const Diagnostic typo = error_about(errors, "grid.restitutio");
    EXPECT_TRUE(contains(typo.message, "did you mean 'restitution'?")) << typo.message;
    EXPECT_TRUE(contains(typo.message,
                         "allowed: nu, mu, gamma_dot, tau, tau_scaled, box, dt, "
                         "restitution, friction"))
        << typo.message;
  }
  {  // a where key of every axis, with its values and the grid's values when nothing matches
    const std::string text = campaign("", "nu = [0.3]\nrestitution = [0.8, 1]\n",
                                      "[[override]]\nwhere = { restitution = 0.9 }\n"
                                      "set = { box = 40 }\n[[override]]\n"
                                      "where = { friction = 1 }\nset = { box = 40 }\n");
    const auto errors = errors_of(text);
    const Diagnostic none = error_about(errors, "override[1].where");
    EXPECT_TRUE(contains(none.message, "restitution in the grid: 0.8, 1")) << none.message;
    EXPECT_TRUE(
        contains(error_about(errors, "override[2].where.friction").message, "expected a string"));
  }
}

TEST(CampaignErrors, BothWindowFormsAtOnce) {
  const std::string text = campaign("measure_strain = 2\nmeasure_time = 100\n", kGrid);
  const Diagnostic d = error_about(errors_of(text), "scene.measure_time");
  EXPECT_TRUE(contains(d.message, "as measure_strain or as measure_time, not both")) << d.message;
}

TEST(CampaignErrors, BadOverrides) {
  const std::string text = campaign("", kGrid, R"([[override]]
where = { nuu = 0.3 }
set = { box = 40 }

[[override]]
where = { nu = 0.3 }
set = { mu = 0.5 }

[[override]]
where = { nu = 0.35 }
set = { box = 40 }

[[override]]
where = { nu = 0.3 }
set = { boxsize = 40 }

[[override]]
where = { nu = 0.3 }

[[override]]
where = { grid = "gird" }
set = { box = 40 }
)");
  const auto errors = errors_of(text);
  const Diagnostic unknown = error_about(errors, "override[1].where.nuu");
  expect_located(unknown, text, "nuu");
  EXPECT_TRUE(contains(unknown.message, "did you mean 'nu'?")) << unknown.message;

  const Diagnostic axis = error_about(errors, "override[2].set.mu");
  expect_located(axis, text, "mu = 0.5");
  EXPECT_TRUE(contains(axis.message, "grid axis")) << axis.message;

  const Diagnostic none = error_about(errors, "override[3].where");
  expect_located(none, text, "nu = 0.35");
  EXPECT_TRUE(contains(none.message, "matches no grid point")) << none.message;
  EXPECT_TRUE(contains(none.message, "nu in the grid: 0.3, 0.7")) << none.message;

  EXPECT_TRUE(
      contains(error_about(errors, "override[4].set.boxsize").message, "did you mean 'box'?"));
  EXPECT_TRUE(contains(error_about(errors, "override[5]").message, "needs set"));
  EXPECT_TRUE(
      contains(error_about(errors, "override[6].where.grid").message, "did you mean 'grid'?"));
}

TEST(CampaignErrors, AllErrorsOfAFileAreCollectedInLineOrder) {
  const std::string text = campaign("boxx = 30\ndt = \"x\"\n", kGrid, "[grids]\n");
  const auto errors = errors_of(text);
  ASSERT_EQ(errors.size(), 3u);
  for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LE(errors[i - 1].line, errors[i].line);
  try {
    test_support::parse(text);
  } catch (const CampaignError& e) {
    // what() holds every message, one per line, so a plain catch still shows them all.
    for (const auto& d : errors) EXPECT_TRUE(contains(e.what(), d.to_string()));
  }
}

TEST(CampaignErrors, TomlSyntaxErrorNamesItsLine) {
  const std::string text = "[campaign]\nseed = 1\n[scene]\nbox = = 30\n";
  const auto errors = errors_of(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].line, 4u);
  // The line's key is named too, though TOML could not read its value.
  EXPECT_TRUE(contains(errors[0].to_string(), "test.toml:4: scene.box: TOML syntax error"))
      << errors[0].to_string();
}

TEST(CampaignErrors, ScaledTorqueOrStrainWindowsWithoutShear) {
  const std::string scaled =
      campaign("warmup_time = 10\nmeasure_time = 10\n",
               "nu = [0.3]\nmu = [0.3]\ngamma_dot = [0]\ntau_scaled = [1]\n");
  const Diagnostic d = error_about(errors_of(scaled), "grid.tau_scaled");
  EXPECT_TRUE(contains(d.message, "needs gamma_dot > 0")) << d.message;

  const std::string strain = campaign("warmup_strain = 1\nmeasure_time = 10\n",
                                      "nu = [0.3]\nmu = [0.3]\ngamma_dot = [0]\n");
  const Diagnostic w = error_about(errors_of(strain), "scene.warmup_strain");
  expect_located(w, strain, "warmup_strain");
  EXPECT_TRUE(contains(w.message, "give it as a time")) << w.message;
}

TEST(CampaignErrors, MeasurementWindowShorterThanOneSample) {
  const std::string text = campaign("measure_time = 0.1\nsample_interval = 50\n", kGrid);
  const Diagnostic d = error_about(errors_of(text), "scene.measure_time");
  EXPECT_TRUE(contains(d.message, "at least one sample")) << d.message;
}

TEST(CampaignErrors, MissingSeedIsAnErrorAndAMissingAxisTakesTheDefaultOfSimulate) {
  const std::string text =
      "[campaign]\nname = \"x\"\n[scene]\nbox = 30\n[grid]\nnu = [0.3]\nmu = [0.3]\n";
  const auto errors = errors_of(text);
  EXPECT_TRUE(contains(error_about(errors, "campaign.seed").message, "missing"));
  EXPECT_EQ(errors.size(), 1u) << errors.front().to_string();
  const Campaign c =
      parse_campaign("[campaign]\nseed = 1\n" + text.substr(text.find("[scene]")), "test.toml");
  ASSERT_EQ(c.runs.size(), 1u);
  EXPECT_EQ(c.runs[0].spec.scene.gamma_dot,
            std::get<double>(spinshear::schema::find_parameter("gamma_dot")->default_value));
}

TEST(CampaignErrors, BadRangeTables) {
  const std::string text =
      campaign("",
               "nu = { from = 0.1, to = 0.5 }\nmu = { from = 0, to = 1, count = 3, log = true }\n"
               "gamma_dot = { from = 1e-3, too = 2e-3, count = 2 }\n");
  const auto errors = errors_of(text);
  EXPECT_TRUE(contains(error_about(errors, "grid.nu").message, "needs from, to and count"));
  EXPECT_TRUE(contains(error_about(errors, "grid.mu").message, "log = true needs from > 0"));
  EXPECT_TRUE(contains(error_about(errors, "grid.gamma_dot.too").message, "did you mean 'to'?"));
}

TEST(CampaignErrors, MissingFile) {
  try {
    load_campaign("/nonexistent/campaign.toml");
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const CampaignError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/campaign.toml: cannot open")) << e.what();
  }
}

}  // namespace
}  // namespace spinshear::runner
