// The speed table of the contact laws and sizes of docs/engine.md: for each law and size
// distribution on the reference scene (ν = 0.7, μ = 0.3, γ̇ = 1e-3, L = 200, Δt = 0.01), the
// engine's rate on one thread, its cost per particle-step against the seed's, and LAMMPS serial
// on the same state with the equivalent pair style (where LAMMPS has one), all in one run.
// Called by bench/law_rates.sh.
//
// Usage: law_rates [seconds per case, default 3] [work dir] [lmp]
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "reference_scene.hpp"
#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/lammps_files.hpp"

namespace {
using namespace spinshear;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

double load_average() {
  double one = 0;
  std::ifstream("/proc/loadavg") >> one;
  return one;
}

struct Case {
  const char* name;
  const char* normal;
  const char* tangential;
  const char* sizes;
  /// LAMMPS's pair style of the same law ("" where it has none).
  std::string lammps_pair;
};

double our_rate(engine::Simulation& sim, std::uint64_t steps) {
  const auto start = std::chrono::steady_clock::now();
  sim.advance(steps);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return static_cast<double>(steps) * static_cast<double>(sim.size()) / seconds;
}

double lammps_rate(const std::string& dir, const std::string& lmp, const std::string& pair,
                   const engine::Scene& s, std::uint64_t steps) {
  {
    std::ofstream in(dir + "/in.rate");
    in.precision(17);
    in << "units lj\ndimension 2\natom_style sphere\nboundary p p p\ncomm_modify vel yes\n"
       << "box tilt large\nread_data state.data\n"
       << pair << "neighbor 0.3 bin\nneigh_modify delay 0 every 1 check yes\ntimestep " << s.dt
       << "\nfix integrate all nve/sphere disc\nfix shear all deform 1 xy erate " << s.gamma_dot
       << " remap v\nfix plane all enforce2d\nthermo " << steps << "\nrun " << steps << "\n";
  }
  if (std::system(("cd " + dir + " && OMP_NUM_THREADS=1 " + lmp +
                   " -in in.rate -log none -echo none > lammps.out 2>&1")
                      .c_str()) != 0) {
    std::cerr << "LAMMPS failed; see " << dir << "/lammps.out\n";
    std::exit(1);
  }
  std::smatch match;
  const std::string out = read_file(dir + "/lammps.out");
  if (!std::regex_search(out, match,
                         std::regex(R"(Loop time of ([0-9.eE+-]+) on 1 procs for ([0-9]+) steps )"
                                    R"(with ([0-9]+) atoms)"))) {
    std::cerr << "no loop time in " << dir << "/lammps.out\n";
    std::exit(1);
  }
  return std::stod(match[2]) * std::stod(match[3]) / std::stod(match[1]);
}
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
  const std::string dir = argc > 2 ? argv[2] : "/tmp/spinshear-law-rates";
  const std::string lmp = argc > 3 ? argv[3] : "lmp";
  std::system(("mkdir -p " + dir).c_str());
  // gran/hooke with m_eff γ_t = m*/Δt is our capped rule (bench/compare_lammps.cpp).
  const std::string capped = fmt::format(
      "pair_style gran/hooke 1.0 NULL 0.0 {:.17g} 0.3 1\npair_coeff * *\n", 1.0 / (3.0 * 0.01));
  const std::string spring = fmt::format(
      "pair_style gran/hooke/history 1.0 {:.17g} 0.0 0.0 0.3 0\npair_coeff * *\n", 2.0 / 7.0);
  const std::string hertz_spring = fmt::format(
      "pair_style gran/hertz/history 1.0 {:.17g} 0.0 0.0 0.3 0\npair_coeff * *\n", 2.0 / 7.0);
  const std::vector<Case> cases = {
      {"seed (hooke, coulomb)", "hooke", "coulomb", "monodisperse", capped},
      {"hertz, coulomb", "hertz", "coulomb", "monodisperse", ""},
      {"hooke, spring", "hooke", "spring", "monodisperse", spring},
      {"hertz, spring", "hertz", "spring", "monodisperse", hertz_spring},
      {"bidisperse (hooke, coulomb)", "hooke", "coulomb", "bidisperse,ratio=1.4,fraction=0.5",
       capped},
      {"bidisperse, spring", "hooke", "spring", "bidisperse,ratio=1.4,fraction=0.5", spring},
  };
  std::fprintf(stderr, "law_rates: %zu cases, about %.0f s each\n", cases.size(), 4 * seconds);
  fmt::print("load average {:.2f} at the start\n\n", load_average());
  fmt::print(
      "| scene | N | spinshear 1 thread | cost per particle-step / seed's | LAMMPS serial | "
      "ss / LAMMPS | load |\n|---|---|---|---|---|---|---|\n");
  double seed_rate = 0;
  for (const Case& c : cases) {
    engine::Scene s = bench::reference_scene(2011);
    s.normal = c.normal;
    s.tangential = c.tangential;
    s.sizes = engine::size_distribution_from_string(c.sizes);
    engine::Simulation sim(s);
    sim.advance(2000);  // leave the lattice start behind
    const double load = load_average();
    const auto n = static_cast<double>(sim.size());
    const auto steps = static_cast<std::uint64_t>(std::max(200.0, seconds * 1e8 / n));
    const double rate = our_rate(sim, steps);
    if (seed_rate == 0) seed_rate = rate;
    double lammps = std::nan("");
    if (!c.lammps_pair.empty()) {
      std::ofstream out(dir + "/state.data");
      schema::write_lammps_data(out, schema::frame_of(sim), "law rates");
      out.close();
      lammps = lammps_rate(dir, lmp, c.lammps_pair, s, std::max<std::uint64_t>(50, steps / 3));
    }
    fmt::print("| {} | {} | {:.3g} | {:.2f} | {} | {} | {:.1f} |\n", c.name, sim.size(), rate,
               seed_rate / rate, std::isnan(lammps) ? "—" : fmt::format("{:.3g}", lammps),
               std::isnan(lammps) ? "—" : fmt::format("{:.2f}", rate / lammps),
               0.5 * (load + load_average()));
    std::fflush(stdout);
  }
  return 0;
}
