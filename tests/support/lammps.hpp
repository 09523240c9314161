#pragma once
// Driving the real LAMMPS (SPINSHEAR_LMP, Debian's `lmp`) from the suites: a script run in a
// folder through the process runner, its output back, and the per-step blocks of a
// `dump custom` read as numbers.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::test_support {

// Runs LAMMPS on `script` in `dir`; returns its screen output (the test fails on an error).
inline std::string run_lammps(const TempDir& dir, const std::string& script) {
  write_text(dir / "in.check", script);
  const auto lammps = run_shell("cd '" + dir.path().string() + "' && OMP_NUM_THREADS=1 " +
                                    SPINSHEAR_LMP + " -in in.check -log none -echo none 2>&1",
                                dir.path());
  EXPECT_EQ(lammps.exit_code, 0) << lammps.out;
  EXPECT_EQ(lammps.out.find("ERROR"), std::string::npos) << lammps.out;
  return lammps.out;
}

inline constexpr const char* kLammpsSetup =
    "units lj\ndimension 2\natom_style sphere\nboundary p p p\ncomm_modify vel yes\n";

/// The rows of each step of a `dump custom ... id c1 c2 ...` sorted by id: step → rows of the
/// columns after the id.
inline std::map<std::uint64_t, std::vector<std::vector<double>>> read_dump_steps(
    const std::string& text) {
  std::map<std::uint64_t, std::vector<std::vector<double>>> steps;
  std::istringstream in(text);
  std::string line;
  std::uint64_t step = 0;
  while (std::getline(in, line)) {
    if (line == "ITEM: TIMESTEP") {
      std::getline(in, line);
      step = std::stoull(line);
      for (int k = 0; k < 7; ++k) std::getline(in, line);  // atoms, box, the column names
      continue;
    }
    std::istringstream row(line);
    double id = 0, value = 0;
    row >> id;
    std::vector<double> values;
    while (row >> value) values.push_back(value);
    steps[step].push_back(values);
  }
  return steps;
}

}  // namespace spinshear::test_support
