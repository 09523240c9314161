// The speed table of the contact laws and sizes of docs/engine.md: for each law and size
// distribution on the reference scene (ν = 0.7, μ = 0.3, γ̇ = 1e-3, L = 200, Δt = 0.01), the
// engine's rate on one thread, its cost per particle-step against the seed's, and LAMMPS serial
// on the same state with the equivalent pair style (where LAMMPS has one), serial and on two MPI
// ranks (`mpirun -np 2`, as bench/compare_lammps.cpp runs the seed's law), and the end-to-end
// rate of the command a user types (`spinshear simulate --normal ... --tangential ...
// --size-distribution ...` at its defaults: placement, warm-up of strain 2, window of strain 5,
// g(r), the summary), all in one run. Rates are per second of processor time (LAMMPS's loop time
// times its CPU share and its ranks; the command's user and system time), so that a busy machine
// slows every side alike. Called by bench/law_rates.sh.
//
// Usage: law_rates [seconds per case, default 3] [work dir] [lmp] [spinshear binary]
//                  [simulate's windows, default "" (its defaults); e.g. "--measure-strain 1"]
//                  [mpirun command, default "mpirun -np 2 --allow-run-as-root --oversubscribe"]
#include <fmt/format.h>
#include <sys/resource.h>
#include <time.h>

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

/// The processor time of this process: on a shared machine the rate per second of processor
/// time is steadier than per second of wall time (the engine runs on one thread here).
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double our_rate(engine::Simulation& sim, std::uint64_t steps) {
  const double start = cpu_seconds();
  sim.advance(steps);
  return static_cast<double>(steps) * static_cast<double>(sim.size()) / (cpu_seconds() - start);
}

/// LAMMPS's rate in atom-steps per second of processor time: `launcher` is empty (serial) or
/// the mpirun prefix that starts `procs` ranks.
double lammps_rate(const std::string& dir, const std::string& lmp, const std::string& launcher,
                   int procs, const std::string& pair, const engine::Scene& s,
                   const std::string& data, std::uint64_t steps) {
  {
    std::ofstream in(dir + "/in.rate");
    in.precision(17);
    in << "units lj\ndimension 2\natom_style sphere\nboundary p p p\ncomm_modify vel yes\n"
       << "box tilt large\nread_data " << data << "\n"
       << pair << "neighbor 0.3 bin\nneigh_modify delay 0 every 1 check yes\ntimestep " << s.dt
       << "\nfix integrate all nve/sphere disc\nfix shear all deform 1 xy erate " << s.gamma_dot
       << " remap v\nfix plane all enforce2d\nthermo " << steps << "\nrun " << steps << "\n";
  }
  const std::string command = "cd " + dir + " && OMP_NUM_THREADS=1 " + launcher + " " + lmp +
                              " -in in.rate -log none -echo none > lammps.out 2>&1";
  if (std::system(command.c_str()) != 0) {
    std::cerr << "LAMMPS failed: " << command << "; see " << dir << "/lammps.out\n";
    std::exit(1);
  }
  std::smatch match;
  const std::string out = read_file(dir + "/lammps.out");
  if (!std::regex_search(out, match,
                         std::regex(R"(Loop time of ([0-9.eE+-]+) on ([0-9]+) procs for ([0-9]+) )"
                                    R"(steps with ([0-9]+) atoms[\s\S]*?([0-9.]+)% CPU use)")) ||
      std::stoi(match[2]) != procs) {
    std::cerr << "no loop time on " << procs << " procs in " << dir << "/lammps.out\n";
    std::exit(1);
  }
  // LAMMPS's loop time is wall time; its CPU share (the mean of its ranks') times its ranks
  // turns it into processor time like ours.
  const double cpu = std::stod(match[1]) * procs * std::stod(match[5]) / 100.0;
  return std::stod(match[3]) * std::stod(match[4]) / cpu;
}
/// The processor time of the children this process has waited for.
double children_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

/// `spinshear simulate` at its defaults with the case's laws and sizes: N × steps per second of
/// the command's processor time.
double command_rate(const std::string& dir, const std::string& spinshear, const Case& c,
                    const std::string& windows) {
  std::string command =
      spinshear + " simulate --json --quiet --normal " + c.normal + " --tangential " + c.tangential;
  if (std::string(c.sizes) != "monodisperse")
    command += std::string(" --size-distribution ") + c.sizes;
  if (!windows.empty()) command += " " + windows;
  command += " > " + dir + "/simulate.json 2> " + dir + "/simulate.err";
  const double start = children_cpu_seconds();
  if (std::system(command.c_str()) != 0) {
    std::cerr << "failed: " << command << "\n" << read_file(dir + "/simulate.err");
    std::exit(1);
  }
  const double cpu = children_cpu_seconds() - start;
  const std::string json = read_file(dir + "/simulate.json");
  std::smatch n, steps;
  if (!std::regex_search(json, n, std::regex(R"re("N": *([0-9]+))re")) ||
      !std::regex_search(json, steps, std::regex(R"re("steps": *([0-9]+))re"))) {
    std::cerr << "no N or steps in " << dir << "/simulate.json\n";
    std::exit(1);
  }
  return std::stod(n[1]) * std::stod(steps[1]) / cpu;
}
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
  const std::string dir = argc > 2 ? argv[2] : "/tmp/spinshear-law-rates";
  const std::string lmp = argc > 3 ? argv[3] : "lmp";
  const std::string spinshear = argc > 4 ? argv[4] : "build/release/bin/spinshear";
  const std::string windows = argc > 5 ? argv[5] : "";
  const std::string mpirun =
      argc > 6 ? argv[6] : "mpirun -np 2 --allow-run-as-root --oversubscribe";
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
  // Every case is set up once and then run in `rounds` alternated rounds; the table gives each
  // case's best round (the one least disturbed by the machine's other work).
  const int rounds = 3;
  std::fprintf(stderr, "law_rates: %zu cases, %d rounds of about %.0f s each\n", cases.size(),
               rounds, 3 * seconds);
  const double load_start = load_average();
  std::vector<engine::Simulation> sims;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    engine::Scene s = bench::reference_scene(2011);
    s.normal = cases[i].normal;
    s.tangential = cases[i].tangential;
    s.sizes = engine::size_distribution_from_string(cases[i].sizes);
    sims.emplace_back(s);
    sims.back().advance(2000);  // leave the lattice start behind
    std::ofstream out(fmt::format("{}/state{}.data", dir, i));
    schema::write_lammps_data(out, schema::frame_of(sims.back()), "law rates");
  }
  std::vector<double> ours(cases.size(), 0.0);
  std::vector<double> theirs(cases.size(), 0.0);
  std::vector<double> theirs_two(cases.size(), 0.0);
  for (int round = 0; round < rounds; ++round) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      engine::Simulation& sim = sims[i];
      const auto n = static_cast<double>(sim.size());
      const auto steps = static_cast<std::uint64_t>(std::max(200.0, seconds * 1e8 / n));
      ours[i] = std::max(ours[i], our_rate(sim, steps));
      if (!cases[i].lammps_pair.empty()) {
        const std::string data = fmt::format("state{}.data", i);
        const std::uint64_t lammps_steps = std::max<std::uint64_t>(50, steps / 5);
        theirs[i] = std::max(theirs[i], lammps_rate(dir, lmp, "", 1, cases[i].lammps_pair,
                                                    sim.scene(), data, lammps_steps));
        theirs_two[i] =
            std::max(theirs_two[i], lammps_rate(dir, lmp, mpirun, 2, cases[i].lammps_pair,
                                                sim.scene(), data, lammps_steps));
      }
    }
  }
  std::vector<double> command(cases.size(), 0.0);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::fprintf(stderr, "law_rates: spinshear simulate, case %zu of %zu\n", i + 1, cases.size());
    command[i] = command_rate(dir, spinshear, cases[i], windows);
  }
  fmt::print(
      "{} cases on the reference scene, the kernel best of {} alternated rounds, then `spinshear "
      "simulate{}` once per case; particle-steps per second of processor time; load average "
      "{:.1f} at the start, {:.1f} at the end\n\n",
      cases.size(), rounds, windows.empty() ? "" : " " + windows, load_start, load_average());
  fmt::print(
      "| scene | N | `simulate` | kernel, 1 thread | cost per particle-step / "
      "seed's (kernel) | LAMMPS serial | LAMMPS -np 2 | kernel / LAMMPS serial | kernel / "
      "LAMMPS -np 2 |\n|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const bool lammps = !cases[i].lammps_pair.empty();
    const auto or_dash = [&](const char* format, double value) {
      return lammps ? fmt::format(fmt::runtime(format), value) : std::string("—");
    };
    fmt::print("| {} | {} | {:.3g} | {:.3g} | {:.2f} | {} | {} | {} | {} |\n", cases[i].name,
               sims[i].size(), command[i], ours[i], ours[0] / ours[i], or_dash("{:.3g}", theirs[i]),
               or_dash("{:.3g}", theirs_two[i]), or_dash("{:.2f}", ours[i] / theirs[i]),
               or_dash("{:.2f}", ours[i] / theirs_two[i]));
  }
  return 0;
}
