// Mistaken and hostile values on the command line (issue 24, items 3, 7 and 9): every usage error
// exits 2 with a message naming the option, no value slips past a range check (NaN, inf, -1, ""),
// and no input size reaches an allocation before the memory budget has seen it: a LAMMPS file
// with a huge box, a box from a file beyond --max-memory and g(r) bins beyond it are refused
// under a virtual-memory limit well below what they used to allocate.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
namespace test_support = spinshear::test_support;
using test_support::ProcessResult;
using test_support::TempDir;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The inputs of the cases: a complete store, a campaign of one run and a folder.
class UsageErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    const ProcessResult made = test_support::spinshear(
        "simulate --quiet --box 10 --gamma-dot 0.05 --warmup-strain 0.01 --measure-strain 0.05 "
        "--sample-interval 5 --record all --snapshot-every 20 --db " +
            (tmp / "s.sqlite").string(),
        tmp.path());
    ASSERT_EQ(made.exit_code, 0) << made.all();
    test_support::write_text(tmp / "c.toml",
                             "[campaign]\nname = \"c\"\nseed = 1\n[scene]\nbox = 10.0\n"
                             "warmup_strain = 0.01\nmeasure_strain = 0.05\nsample_interval = 5\n"
                             "[grid]\nnu = [0.5]\nmu = [0.3]\ngamma_dot = [0.05]\n");
    fs::create_directory(tmp / "folder");
  }
  ProcessResult run(const std::string& arguments) {
    return test_support::spinshear(arguments, tmp.path());
  }
  std::string path(const std::string& name) const { return "'" + (tmp / name).string() + "'"; }
  TempDir tmp;
};

// The reproducers of item 7: each exited 1, fell back to a default, passed a range check or
// printed a misleading message.
TEST_F(UsageErrors, EveryMistakeExits2AndNamesTheOption) {
  const std::string quick =
      "simulate --quiet --box 10 --warmup-strain 0.01 --measure-strain 0.02 --sample-interval 5 ";
  struct Case {
    std::string arguments, named;
  };
  const std::vector<Case> cases = {
      {quick + "--db " + path("folder"), "--db"},
      {quick + "--db /dev/null", "--db"},
      {quick + "--db ''", "--db"},
      {quick + "--record ''", "--record"},
      {"export " + path("s.sqlite") + " --format extxyz --out " + path("f.xyz") + " --frames x",
       "--frames"},
      {"export " + path("s.sqlite") + " --out " + path("f.xyz"), "--format"},
      {"status /dev/null", "/dev/null"},
      {"run " + path("c.toml") + " --dir '' --dry-run", "--dir"},
      {"merge " + path("folder") + " --out ''", "--out"},
      {"plan " + path("c.toml") + " --calibration-seconds nan", "--calibration-seconds"},
      {"run-one " + path("c.toml") + " --index 0 --progress-seconds nan", "--progress-seconds"},
      {"plan " + path("c.toml") + " --tolerance 5% --confidence nan", "--confidence"},
      {"tables " + path("s.sqlite") + " --out " + path("t") + " --nu-tolerance nan",
       "--nu-tolerance"},
      {"tables " + path("s.sqlite") + " --out " + path("t") + " --nu-jamming nan", "--nu-jamming"},
      {"plan " + path("c.toml") + " --rate inf", "--rate"},
      {"run " + path("c.toml") + " --backend slurm --dry-run --max-parallel -1", "--max-parallel"},
      {"run " + path("c.toml") + " --backend slurm --dry-run --spinshear /no/such/spinshear",
       "--spinshear"},
      {quick + "--threads 257", "--threads"},
      {quick + "--profile-bin-width 1e-8", "profile_bin_width"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = run(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << "spinshear " << c.arguments << ":\n" << r.all();
    EXPECT_TRUE(contains(r.err, c.named)) << "spinshear " << c.arguments << ":\n" << r.err;
    EXPECT_FALSE(contains(r.all(), "Permission denied")) << c.arguments << ":\n" << r.all();
  }
  // Not "invalid --box" for a bin width, nor "0 s" for an infinite rate.
  EXPECT_FALSE(contains(run(quick + "--profile-bin-width 1e-8").err, "invalid --box"));
  const ProcessResult missing =
      run("run " + path("c.toml") + " --backend slurm --dry-run --spinshear /no/such/spinshear");
  EXPECT_TRUE(contains(missing.err, "no such file")) << missing.err;
  // The message allows <= 256 threads: 256 is taken.
  const ProcessResult most = run(quick + "--threads 256");
  EXPECT_EQ(most.exit_code, 0) << most.all();
  // Nothing was written where a mistaken option pointed.
  EXPECT_FALSE(fs::exists(tmp / "f.xyz"));
  EXPECT_TRUE(fs::is_empty(tmp / "folder"));
}

// A grid of millions of points is refused at once (it ran for minutes before any output).
TEST_F(UsageErrors, APlanOfMillionsOfRunsIsRefusedAtOnce) {
  test_support::write_text(tmp / "huge.toml",
                           "[campaign]\nseed = 1\n[grid]\nnu = { from = 0.1, to = 0.8, count = "
                           "2000 }\nmu = { from = 0.0, to = 1.0, count = 2000 }\ngamma_dot = "
                           "[0.01]\n");
  // Refused from the axes' counts before a point is expanded (MemoryEstimate tests the reader);
  // no wall-clock bound here: the machine is shared.
  const ProcessResult r = run("plan " + path("huge.toml") + " --rate 1e6 --summary");
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_TRUE(contains(r.err, "4000000 runs")) << r.err;
  EXPECT_TRUE(contains(r.err, "split the study into several campaigns")) << r.err;
}

// Item 3: a 3 kB LAMMPS data file with a box side of 2^33 crashed `simulate --initial` and
// `plan` with SIGSEGV (cells*cells overflowed to 0); a file's box of 1e4 reached 592 MB before
// --max-memory 100M refused it; g(r) bins of width 1e-7 reached 790 MB; 1e-300 printed g0 = 0.
// Under `ulimit -v` of 400 MB each is now a usage error naming its input, not a crash or an
// out-of-memory failure.
TEST_F(UsageErrors, NoInputSizeIsAllocatedBeforeTheMemoryBudgetHasSeenIt) {
  const std::string spinshear = SPINSHEAR_BINARY;
  // A packing exported as a LAMMPS data file, then its box blown up.
  ASSERT_EQ(
      run("export " + path("s.sqlite") + " --format lammps-data --out " + path("p.data")).exit_code,
      0);
  const std::string packing = test_support::read_text(tmp / "p.data");
  const auto with_box = [&packing](const std::string& side) {
    std::string text;
    std::istringstream in(packing);
    for (std::string line; std::getline(in, line);) {
      if (contains(line, "xlo xhi")) line = "0 " + side + " xlo xhi";
      if (contains(line, "ylo yhi")) line = "0 " + side + " ylo yhi";
      if (contains(line, "xy xz yz")) line = "0 0 0 xy xz yz";  // unsheared, as a start must be
      text += line + "\n";
    }
    return text;
  };
  test_support::write_text(tmp / "huge.data", with_box("8589934592"));  // 2^33
  test_support::write_text(tmp / "large.data", with_box("10000"));
  ASSERT_LT(fs::file_size(tmp / "huge.data"), 20000u);
  test_support::write_text(tmp / "huge.toml",
                           "[campaign]\nseed = 1\n[scene]\ninitial = \"huge.data\"\n"
                           "gamma_dot = 0.01\n[grid]\nmu = [0.3]\n");
  const std::string limited = "ulimit -v 400000; " + spinshear + " ";
  struct Case {
    std::string arguments, named;
  };
  const std::vector<Case> cases = {
      {"simulate --quiet --initial " + path("huge.data"), "invalid --initial"},
      {"simulate --quiet --initial " + path("large.data") + " --max-memory 100M",
       "invalid --initial"},
      {"plan " + path("huge.toml") + " --rate 1e6", "initial"},
      {"simulate --quiet --gr-bin-width 1e-7 --max-memory 100M", "invalid --gr-bin-width"},
      {"simulate --quiet --gr-bin-width 1e-8", "invalid --gr-bin-width"},
      {"simulate --quiet --gr-bin-width 1e-300", "invalid --gr-bin-width"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = test_support::run_shell(limited + c.arguments, tmp.path());
    EXPECT_EQ(r.signal, 0) << c.arguments << ":\n" << r.all();
    EXPECT_EQ(r.exit_code, 2) << c.arguments << ":\n" << r.all();
    EXPECT_TRUE(contains(r.err, c.named)) << c.arguments << ":\n" << r.err;
    EXPECT_FALSE(contains(r.err, "out of memory")) << c.arguments << ":\n" << r.err;
    EXPECT_FALSE(contains(r.err, "bad_alloc")) << c.arguments << ":\n" << r.err;
  }
}

}  // namespace
