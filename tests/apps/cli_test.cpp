// End-to-end tests of the spinshear executable: what a user types and sees.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "support/process.hpp"
#include "support/temp_dir.hpp"
#include "support/test_names.hpp"

namespace {

namespace test_support = spinshear::test_support;

using test_support::ProcessResult;

// spinshear ARGUMENTS, the arguments as shell words, through the support's process runner.
ProcessResult run(const std::string& arguments) {
  return test_support::spinshear(arguments);
}

// Any shell command line (jq, python3).
ProcessResult run_command(const std::string& command) {
  return test_support::run_shell(command);
}

struct BadOption {
  const char* arguments;
  const char* option;  // the option the message must name
  const char* range;   // the allowed range the message must state
};

void PrintTo(const BadOption& bad, std::ostream* out) {
  *out << bad.arguments;
}

class SimulateRejects : public ::testing::TestWithParam<BadOption> {};

TEST_P(SimulateRejects, WithAMessageNamingTheOptionAndItsRange) {
  const ProcessResult r = run(std::string("simulate --quiet ") + GetParam().arguments);
  EXPECT_NE(r.exit_code, 0) << r.all();
  EXPECT_NE(r.all().find(GetParam().option), std::string::npos) << r.all();
  EXPECT_NE(r.all().find(GetParam().range), std::string::npos) << r.all();
  EXPECT_EQ(r.all().find("terminate called"), std::string::npos) << r.all();
}

INSTANTIATE_TEST_SUITE_P(
    Section1, SimulateRejects,
    ::testing::Values(BadOption{"--nu 0.95", "--nu", "(0, 0.9069)"},
                      BadOption{"--nu 0", "--nu", "(0, 0.9069)"},
                      BadOption{"--mu -0.1", "--mu", ">= 0"},
                      BadOption{"--gamma-dot -1e-3", "--gamma-dot", ">= 0"},
                      BadOption{"--dt 0.3", "--dt", "(0, 0.2)"},
                      BadOption{"--box 5", "--box", ">= 8"},
                      BadOption{"--friction static", "--friction", "'capped' or 'sign'"},
                      BadOption{"--gamma-dot 0", "--warmup", "give it as a time"},
                      BadOption{"--tau 1e-6 --tau-scaled 1", "--tau", "not both"},
                      BadOption{"--nu abc", "--nu", "not a number"}),
    [](const ::testing::TestParamInfo<BadOption>& param) {
      return test_support::test_name(param.param.arguments);
    });

// Values that look like numbers to a lenient parser: each is refused with a named error and
// exit 2 (before, '' was 0, -1 / 2^64 / 1e23 all became one seed, and 0x10 was 16).
struct NotQuiteANumber {
  const char* arguments;
  const char* message;  // the named error
};

void PrintTo(const NotQuiteANumber& bad, std::ostream* out) {
  *out << bad.arguments;
}

class SimulateRefusesNotQuiteNumbers : public ::testing::TestWithParam<NotQuiteANumber> {};

TEST_P(SimulateRefusesNotQuiteNumbers, WithExit2AndANamedError) {
  const std::string arguments = GetParam().arguments;
  const ProcessResult r =
      run("simulate --quiet " + std::string(arguments.starts_with("--box") ? "" : "--box 10 ") +
          arguments);
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_NE(r.all().find(GetParam().message), std::string::npos) << r.all();
}

INSTANTIATE_TEST_SUITE_P(
    Item5, SimulateRefusesNotQuiteNumbers,
    ::testing::Values(
        NotQuiteANumber{"--mu ''", "invalid --mu: mu must be >= 0, got an empty value"},
        NotQuiteANumber{"--seed -1",
                        "invalid --seed: seed must be an integer >= 0, got '-1' (negative)"},
        NotQuiteANumber{"--seed 18446744073709551616",
                        "invalid --seed: seed must be an integer >= 0, got '18446744073709551616' "
                        "(beyond 2^64 - 1)"},
        NotQuiteANumber{"--seed 1e23",
                        "invalid --seed: seed must be an integer >= 0, got '1e23' (not a plain "
                        "decimal integer)"},
        NotQuiteANumber{"--box 0x10",
                        "invalid --box: box must be >= 8 [a], got '0x10' (not a number)"},
        NotQuiteANumber{"--box ' 16'",
                        "invalid --box: box must be >= 8 [a], got ' 16' (not a number)"},
        NotQuiteANumber{"--dt 1e999", "(too large or too small for a double)"},
        NotQuiteANumber{"--sample-interval 5.0", "(not a plain decimal integer)"}),
    [](const ::testing::TestParamInfo<NotQuiteANumber>& param) {
      return test_support::test_name(param.param.arguments);
    });

// Every usage error exits 2 (docs/slurm.md), CLI11's own parse errors included; a run that
// fails exits 1; --help and --version exit 0.
TEST(ExitCodes, UsageErrorsExit2AFailedRunExits1) {
  for (const char* usage : {"simulate --no-such-option", "simulate --nu", "no-such-command", "",
                            "simulate --checkpoint-every 5", "plan", "simulate --nu 0.5 0.6"}) {
    const ProcessResult r = run(usage);
    EXPECT_EQ(r.exit_code, 2) << "spinshear " << usage << ": " << r.all();
  }
  const ProcessResult unstable =
      run("simulate --quiet --box 10 --nu 0.8 --gamma-dot 1 --dt 0.19 "
          "--warmup-strain 1 --measure-strain 100 --sample-interval 1");
  EXPECT_EQ(unstable.exit_code, 1) << unstable.all();
  EXPECT_NE(unstable.all().find("unstable"), std::string::npos) << unstable.all();
  EXPECT_EQ(run("simulate --help").exit_code, 0);
  EXPECT_EQ(run("--version").exit_code, 0);
}

// A box whose N = nu L^2 / pi is no count of disks is refused in the registry's words, with the
// range (before: "N = inf disks, an estimated inf B").
TEST(Memory, ABoxBeyondAnyDiskCountNamesTheOptionAndItsRange) {
  const ProcessResult r = run("simulate --quiet --box 1e308");
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_NE(r.all().find("invalid --box: box must be >= 8 [a] and < 4.549e+09 at nu = 0.7 (N = "
                         "nu L^2 / pi < 2^62 disks), got 1e+308: the box is too large"),
            std::string::npos)
      << r.all();
  EXPECT_EQ(r.all().find("inf"), std::string::npos) << r.all();
}

// Memory before allocation: a box too large for the machine is refused at once, naming the
// option, N and the estimate (before: std::bad_alloc after gigabytes, or a max_size() error).
TEST(Memory, AHugeBoxIsRefusedBeforeAnythingIsAllocated) {
  for (const char* box : {"1e5", "1e6"}) {
    const ProcessResult r = run(std::string("simulate --quiet --box ") + box);
    EXPECT_EQ(r.exit_code, 2) << r.all();
    EXPECT_NE(r.all().find("invalid --box: box = "), std::string::npos) << r.all();
    EXPECT_NE(r.all().find(" gives N = "), std::string::npos) << r.all();
    EXPECT_NE(r.all().find("an estimated "), std::string::npos) << r.all();
    EXPECT_NE(r.all().find("--max-memory"), std::string::npos) << r.all();
    EXPECT_EQ(r.all().find("bad_alloc"), std::string::npos) << r.all();
    EXPECT_EQ(r.all().find("max_size"), std::string::npos) << r.all();
  }
  const ProcessResult capped = run("simulate --quiet --box 1000 --max-memory 100M");
  EXPECT_EQ(capped.exit_code, 2) << capped.all();
  EXPECT_NE(capped.all().find("N = 2.228e+05 disks, an estimated 171 MB of memory: beyond the "
                              "limit of 100 MB (--max-memory)"),
            std::string::npos)
      << capped.all();
  const ProcessResult bad = run("simulate --quiet --max-memory 1x");
  EXPECT_EQ(bad.exit_code, 2) << bad.all();
  EXPECT_NE(bad.all().find("invalid --max-memory"), std::string::npos) << bad.all();
}

TEST(Simulate, JsonSummaryHasEveryRequiredField) {
  const ProcessResult r =
      run("simulate --quiet --json --nu 0.6 --box 12 --gamma-dot 0.02 --warmup-strain 0.5 "
          "--measure-strain 1 --sample-every 10");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"N", "nu", "steps", "wall_seconds", "particle_steps_per_second"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key :
       {"sigma_plus", "sigma_minus", "sigma_plus_kinetic", "sigma_plus_contact", "pressure",
        "pressure_contact", "T_t", "T_r", "R", "Phi", "dissipation", "Z", "g0"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j[key]["mean"].is_number()) << key;
    EXPECT_TRUE(j[key]["stderr"].is_number()) << key;
  }
  EXPECT_EQ(j["N"].get<int>(), 28);  // round(0.6 · 144 / π)
  EXPECT_GT(j["sigma_plus"]["mean"].get<double>(), 0.0);
  EXPECT_GT(j["steps"].get<int>(), 0);
}

TEST(Simulate, TableShowsBagnoldValuesAndProgressGoesToStderr) {
  const ProcessResult quiet_stdout =
      run("simulate --box 12 --gamma-dot 0.005 --warmup-strain 0.1 --measure-strain 0.2");
  ASSERT_EQ(quiet_stdout.exit_code, 0);
  EXPECT_NE(quiet_stdout.out.find("Bagnold"), std::string::npos);
  EXPECT_EQ(quiet_stdout.out.find("ETA"), std::string::npos) << "progress must not go to stdout";
  const ProcessResult both =
      run("simulate --box 12 --gamma-dot 0.005 --warmup-strain 0.1 --measure-strain 0.2");
  EXPECT_NE(both.all().find("ETA"), std::string::npos) << "progress goes to stderr";
}

// The first progress line comes before any rate is measured: it says so instead of "0 steps/s,
// ETA 0 s"; the later lines carry the rate. Ctrl-C (SIGINT) while writing a store: one message.
TEST(Simulate, TheFirstProgressLineHasNoRateAndCtrlCPrintsOneMessage) {
  test_support::TempDir dir("spinshear-cli");
  const std::string db = (dir.path() / "run.sqlite").string();
  test_support::Process p({"simulate", "--nu", "0.6", "--box", "20", "--gamma-dot", "1e-2",
                           "--warmup-strain", "1", "--measure-strain", "5000", "--db", db},
                          dir.path());
  auto progress_lines = [&p] {
    std::vector<std::string> lines;
    std::istringstream text(p.err());
    for (std::string line; std::getline(text, line);)
      if (line.starts_with("step ")) lines.push_back(line);
    return lines;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (progress_lines().size() < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::vector<std::string> lines = progress_lines();
  ASSERT_GE(lines.size(), 2u) << p.err();
  EXPECT_EQ(lines[0].find("steps/s"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[0].find(", ETA "), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("rate and ETA from the next line on"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find(" steps/s, ETA "), std::string::npos) << lines[1];
  EXPECT_EQ(lines[1].find(" 0 steps/s"), std::string::npos) << lines[1];

  p.signal_it(SIGINT);
  const test_support::ProcessResult stopped = p.wait();
  EXPECT_EQ(stopped.exit_code, 1) << stopped.err;
  std::size_t messages = 0;
  for (std::size_t at = 0; (at = stopped.err.find("again to continue", at)) != std::string::npos;
       ++at)
    ++messages;
  EXPECT_EQ(messages, 1u) << stopped.err;
  EXPECT_NE(stopped.err.find("interrupted by a signal at step"), std::string::npos) << stopped.err;
}

// Without shear the profile deviation is undefined: "n/a" in the table, null in the JSON, also
// when read back from a store.
TEST(Simulate, WithoutShearTheProfileDeviationIsNotApplicable) {
  const std::string scene =
      "simulate --quiet --nu 0.5 --box 12 --gamma-dot 0 --warmup-time 2 --measure-time 5 "
      "--sample-every 10";
  const ProcessResult table = run(scene);
  ASSERT_EQ(table.exit_code, 0) << table.out;
  EXPECT_NE(table.out.find("shear profile deviation n/a"), std::string::npos) << table.out;
  EXPECT_EQ(table.out.find("Bagnold"), std::string::npos) << table.out;
  const ProcessResult json = run(scene + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j["profile_deviation"].is_null()) << j["profile_deviation"];
  EXPECT_TRUE(j["tau_scaled"].is_null()) << j["tau_scaled"];
  EXPECT_FALSE(j["sigma_plus"].contains("bagnold"));

  test_support::TempDir dir("spinshear-cli");
  const std::string db = " --db " + (dir.path() / "run.sqlite").string();
  ASSERT_EQ(run(scene + " --json" + db).exit_code, 0);
  const ProcessResult again = run(scene + " --json" + db);  // read back from the store
  ASSERT_EQ(again.exit_code, 0) << again.out;
  const auto stored = nlohmann::json::parse(again.out);
  EXPECT_EQ(stored["outcome"], "already_complete");
  EXPECT_TRUE(stored["profile_deviation"].is_null()) << stored["profile_deviation"];
}

// simulate --json: a schema version, a unit for every number, tau_scaled and the Bagnold values
// exactly as the table prints them; read by the real jq and by the Python block of
// docs/python.md.
TEST(Simulate, JsonCarriesUnitsTauScaledAndBagnoldValues) {
  const std::string scene =
      "simulate --quiet --nu 0.6 --box 14 --gamma-dot 1e-2 --tau-scaled 2 --warmup-strain 0.5 "
      "--measure-strain 2 --sample-every 10";
  const ProcessResult json = run(scene + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["schema_version"], 2);
  ASSERT_TRUE(j["units"].is_object());
  // Every estimate carries its window's drift test; g0 its window and the stability check.
  EXPECT_TRUE(j["sigma_plus"]["stationary"].is_boolean());
  EXPECT_TRUE(j["sigma_plus"]["drift_z"].is_number());
  EXPECT_GT(j["g0"]["window"].get<double>(), 0.0);
  EXPECT_TRUE(j["g0"]["stability"]["double_window"].is_number());
  EXPECT_DOUBLE_EQ(j["g0_fit"]["fit_width"].get<double>(), 0.1);
  std::size_t numbers = 0, estimates = 0;
  for (const auto& [key, value] : j.items()) {
    if (key == "units" || key == "schema_version") continue;
    if (value.is_number() || value.is_null()) {
      ++numbers;
      ASSERT_TRUE(j["units"].contains(key)) << key << " has no unit";
      EXPECT_FALSE(j["units"][key].get<std::string>().empty()) << key;
    } else if (value.is_object()) {
      ++estimates;
      ASSERT_TRUE(j["units"].contains(key)) << key << " has no unit";
      EXPECT_EQ(value["unit"], j["units"][key]) << key;
      // r = R/γ̇ is a Bagnold number already.
      EXPECT_TRUE(key == "r" || value.contains("bagnold")) << key;
    }
  }
  EXPECT_GT(numbers, 10u);
  EXPECT_GT(estimates, 30u);
  // Units from the registry and from the observables.
  EXPECT_EQ(j["units"]["gamma_dot"], "1/t_col");
  EXPECT_EQ(j["units"]["box"], "a");
  EXPECT_EQ(j["units"]["sigma_plus"], "m/t^2");
  EXPECT_EQ(j["units"]["T_t"], "a^2/t^2");
  EXPECT_EQ(j["units"]["wall_seconds"], "s");
  EXPECT_EQ(j["units"]["tau_scaled"], "1");

  // The table of the same (deterministic) run prints the same values.
  const ProcessResult table = run(scene);
  ASSERT_EQ(table.exit_code, 0) << table.out;
  EXPECT_NE(table.out.find("(tau_scaled = tau/gamma_dot^2 = " +
                           fmt::format("{:g}", j["tau_scaled"].get<double>()) + ")"),
            std::string::npos)
      << table.out;
  EXPECT_NEAR(j["tau_scaled"].get<double>(), 2.0, 1e-12);
  std::istringstream rows(table.out);
  std::size_t compared = 0;
  for (std::string row; std::getline(rows, row);) {
    const std::string name = row.substr(0, row.find(' '));
    if (name.empty() || !j.contains(name) || !j[name].is_object() || row.find("  ") == 0) continue;
    const std::string bagnold = fmt::format("{:14.5g}", j[name]["bagnold"].get<double>());
    EXPECT_NE(row.find(bagnold), std::string::npos) << row << "\nJSON: " << bagnold;
    EXPECT_NE(row.find(" " + j[name]["unit"].get<std::string>() + " "), std::string::npos) << row;
    ++compared;
  }
  EXPECT_GT(compared, 30u) << table.out;

  // The real jq reads it.
  test_support::TempDir dir("spinshear-cli");
  const auto file = dir.path() / "run.json";
  test_support::write_text(file, json.out);
  const ProcessResult jq = run_command(
      "jq -r '.sigma_plus.bagnold, .units.sigma_plus, .tau_scaled' '" + file.string() + "'");
  ASSERT_EQ(jq.exit_code, 0) << jq.all();
  std::istringstream jq_lines(jq.out);
  std::string bagnold, unit, tau_scaled;
  std::getline(jq_lines, bagnold);
  std::getline(jq_lines, unit);
  std::getline(jq_lines, tau_scaled);
  EXPECT_DOUBLE_EQ(std::stod(bagnold), j["sigma_plus"]["bagnold"].get<double>());
  EXPECT_EQ(unit, "m/t^2");
  EXPECT_DOUBLE_EQ(std::stod(tau_scaled), j["tau_scaled"].get<double>());

  // ... and so does the Python block of docs/python.md's simulate --json section.
  const std::string doc = test_support::read_text(SPINSHEAR_PYTHON_DOC);
  const auto section = doc.find("## Reading `simulate --json`");
  ASSERT_NE(section, std::string::npos);
  const auto begin = doc.find("```python\n", section);
  ASSERT_NE(begin, std::string::npos);
  const auto end = doc.find("```", begin + 10);
  const auto script = dir.path() / "read_json.py";
  test_support::write_text(script, doc.substr(begin + 10, end - begin - 10));
  // Debian's python3-pandas belongs to the system interpreter (a pyenv python3 on PATH lacks it).
  const std::string python =
      std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const ProcessResult py =
      run_command(python + " '" + script.string() + "' '" + file.string() + "'");
  ASSERT_EQ(py.exit_code, 0) << py.all();
  EXPECT_NE(py.out.find("tau_scaled = 2"), std::string::npos) << py.out;
  EXPECT_NE(py.out.find("sigma_plus"), std::string::npos) << py.out;
  EXPECT_NE(py.out.find(std::to_string(estimates) + " estimates"), std::string::npos) << py.out;
}

}  // namespace
