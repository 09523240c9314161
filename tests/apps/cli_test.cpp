// End-to-end tests of the spinshear executable: what a user types and sees.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct Result {
  int exit_code;
  std::string output;  // stdout and stderr
  std::string out;     // stdout only
};

Result run(const std::string& arguments, bool merge_stderr = true) {
  const std::string command =
      std::string(SPINSHEAR_BINARY) + " " + arguments + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* pipe = popen(command.c_str(), "r");
  std::string text;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    text.append(buffer.data(), n);
  const int status = pclose(pipe);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return {code, text, text};
}

struct BadOption {
  const char* arguments;
  const char* option;  // the option the message must name
  const char* range;   // the allowed range the message must state
};

class SimulateRejects : public ::testing::TestWithParam<BadOption> {};

TEST_P(SimulateRejects, WithAMessageNamingTheOptionAndItsRange) {
  const Result r = run(std::string("simulate --quiet ") + GetParam().arguments);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(GetParam().option), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(GetParam().range), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("terminate called"), std::string::npos) << r.output;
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
                      BadOption{"--nu abc", "--nu", "not a number"}));

// Values that look like numbers to a lenient parser: each is refused with a named error and
// exit 2 (before, '' was 0, -1 / 2^64 / 1e23 all became one seed, and 0x10 was 16).
struct NotQuiteANumber {
  const char* arguments;
  const char* message;  // the named error
};

class SimulateRefusesNotQuiteNumbers : public ::testing::TestWithParam<NotQuiteANumber> {};

TEST_P(SimulateRefusesNotQuiteNumbers, WithExit2AndANamedError) {
  const std::string arguments = GetParam().arguments;
  const Result r = run("simulate --quiet " +
                       std::string(arguments.starts_with("--box") ? "" : "--box 10 ") + arguments);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(GetParam().message), std::string::npos) << r.output;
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
        NotQuiteANumber{"--sample-interval 5.0", "(not a plain decimal integer)"}));

// Every usage error exits 2 (docs/slurm.md), CLI11's own parse errors included; a run that
// fails exits 1; --help and --version exit 0.
TEST(ExitCodes, UsageErrorsExit2AFailedRunExits1) {
  for (const char* usage : {"simulate --no-such-option", "simulate --nu", "no-such-command", "",
                            "simulate --checkpoint-every 5", "plan", "simulate --nu 0.5 0.6"}) {
    const Result r = run(usage);
    EXPECT_EQ(r.exit_code, 2) << "spinshear " << usage << ": " << r.output;
  }
  const Result unstable =
      run("simulate --quiet --box 10 --nu 0.8 --gamma-dot 1 --dt 0.19 "
          "--warmup-strain 1 --measure-strain 100 --sample-interval 1");
  EXPECT_EQ(unstable.exit_code, 1) << unstable.output;
  EXPECT_NE(unstable.output.find("unstable"), std::string::npos) << unstable.output;
  EXPECT_EQ(run("simulate --help").exit_code, 0);
  EXPECT_EQ(run("--version").exit_code, 0);
}

// A box whose N = nu L^2 / pi is no count of disks is refused in the registry's words, with the
// range (before: "N = inf disks, an estimated inf B").
TEST(Memory, ABoxBeyondAnyDiskCountNamesTheOptionAndItsRange) {
  const Result r = run("simulate --quiet --box 1e308");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("invalid --box: box must be >= 8 [a] and < 4.549e+09 at nu = 0.7 (N = "
                          "nu L^2 / pi < 2^62 disks), got 1e+308: the box is too large"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("inf"), std::string::npos) << r.output;
}

// Memory before allocation: a box too large for the machine is refused at once, naming the
// option, N and the estimate (before: std::bad_alloc after gigabytes, or a max_size() error).
TEST(Memory, AHugeBoxIsRefusedBeforeAnythingIsAllocated) {
  for (const char* box : {"1e5", "1e6"}) {
    const Result r = run(std::string("simulate --quiet --box ") + box);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("invalid --box: box = "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(" gives N = "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("an estimated "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--max-memory"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("max_size"), std::string::npos) << r.output;
  }
  const Result capped = run("simulate --quiet --box 1000 --max-memory 100M");
  EXPECT_EQ(capped.exit_code, 2) << capped.output;
  EXPECT_NE(capped.output.find("N = 2.228e+05 disks, an estimated 171 MB of memory: beyond the "
                               "limit of 100 MB (--max-memory)"),
            std::string::npos)
      << capped.output;
  const Result bad = run("simulate --quiet --max-memory 1x");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("invalid --max-memory"), std::string::npos) << bad.output;
}

TEST(Simulate, JsonSummaryHasEveryRequiredField) {
  const Result r =
      run("simulate --quiet --json --nu 0.6 --box 12 --gamma-dot 0.02 --warmup-strain 0.5 "
          "--measure-strain 1 --sample-every 10",
          false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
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
  const Result quiet_stdout =
      run("simulate --box 12 --gamma-dot 0.005 --warmup-strain 0.1 --measure-strain 0.2", false);
  ASSERT_EQ(quiet_stdout.exit_code, 0);
  EXPECT_NE(quiet_stdout.out.find("Bagnold"), std::string::npos);
  EXPECT_EQ(quiet_stdout.out.find("ETA"), std::string::npos) << "progress must not go to stdout";
  const Result both =
      run("simulate --box 12 --gamma-dot 0.005 --warmup-strain 0.1 --measure-strain 0.2");
  EXPECT_NE(both.output.find("ETA"), std::string::npos) << "progress goes to stderr";
}

}  // namespace
