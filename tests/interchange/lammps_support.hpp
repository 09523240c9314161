#pragma once
// Driving the real LAMMPS (SPINSHEAR_LMP, Debian's `lmp`) from the interchange tests: a script
// run in a folder, its output back, and the per-step blocks of a `dump custom` read as numbers.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../schema/test_support.hpp"

namespace spinshear::schema::testing {

// Runs LAMMPS on `script` in `dir`; returns its screen output (the test fails on an error).
inline std::string run_lammps(const TempDir& dir, const std::string& script) {
  write_text(dir / "in.check", script);
  const std::string command = "cd '" + dir.path().string() + "' && OMP_NUM_THREADS=1 " +
                              SPINSHEAR_LMP +
                              " -in in.check -log none -echo none > lammps.out 2>&1";
  const int status = std::system(command.c_str());
  const std::string out = read_text(dir / "lammps.out");
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(out.find("ERROR"), std::string::npos) << out;
  return out;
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

}  // namespace spinshear::schema::testing
