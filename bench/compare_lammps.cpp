// The benchmark table of docs/engine.md: spinshear on 1 and 2 threads next to LAMMPS serial
// and LAMMPS on 2 MPI ranks, from the same state, for N = 1e3 … 1e6 at ν = 0.1, 0.7, 0.8,
// all in one run. Called by bench/compare_lammps.sh.
//
// The scene: μ = 0.3, γ̇ = 1e-3, τ̃ = 0, Δt = 0.01, L = √(N π / ν). LAMMPS: pair gran/hooke
// with k_n = 1, no normal damping, tangential damping m_eff γ_t = m*/Δt so that its cap
// min(μ F_n, m_eff γ_t |v_t|) is our capped rule; fix nve/sphere disc; fix deform xy erate
// remap v (Lees–Edwards); fix enforce2d; neighbor skin 0.3 as ours.
//
// Usage: compare_lammps [seconds per case, default 2] [work dir] [lmp] [mpirun command]
// Each case runs about that long at 1e8 particle-steps/s (LAMMPS a third of the steps).
#include <fmt/format.h>

#include <algorithm>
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

namespace {
using namespace spinshear::engine;

void write_lammps_data(const Simulation& sim, const std::string& path) {
  const auto& p = sim.particles();
  const double length = sim.box().length();
  std::ofstream out(path);
  out.precision(17);
  out << "spinshear state at step " << sim.step_count() << "\n\n"
      << p.size() << " atoms\n1 atom types\n\n"
      << "0 " << length << " xlo xhi\n0 " << length
      << " ylo yhi\n-0.5 0.5 zlo zhi\n"
      // The current offset Δ is LAMMPS's tilt xy modulo the box.
      << sim.offset() << " 0 0 xy xz yz\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out << i + 1 << " 1 2.0 " << 1.0 / M_PI << " " << p.x[i] << " " << p.y[i] << " 0\n";
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out << i + 1 << " " << p.vx[i] << " " << p.vy[i] << " 0 0 0 " << p.omega[i] << "\n";
}

void write_lammps_input(const Scene& s, const std::string& data, const std::string& path,
                        std::uint64_t steps, double skin) {
  const double tangential_mass = 1.0 / (2.0 * (1.0 + 1.0 / kInertiaFactor));  // m*
  const double effective_mass = 0.5;                                          // m_i m_j/(m_i+m_j)
  const double gamma_t = tangential_mass / (effective_mass * s.dt);
  std::ofstream in(path);
  in << "units lj\ndimension 2\natom_style sphere\nboundary p p p\ncomm_modify vel yes\n"
     << "box tilt large\nread_data " << data << "\nset type 1 mass 1.0\n"
     << "pair_style gran/hooke 1.0 NULL 0.0 " << gamma_t << " " << s.mu << " 1\n"
     << "pair_coeff * *\nneighbor " << skin << " bin\nneigh_modify delay 0 every 1 check yes\n"
     << "timestep " << s.dt << "\n"
     << "fix integrate all nve/sphere disc\nfix shear all deform 1 xy erate " << s.gamma_dot
     << " remap v\n"
     << "fix plane all enforce2d\nthermo " << steps << "\nrun " << steps << "\n";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string command_output(const std::string& command) {
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[256];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
    pclose(pipe);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

double load_average() {
  double one = 0;
  std::ifstream("/proc/loadavg") >> one;
  return one;
}

// LAMMPS's rate in atom-steps/s: `launcher` is empty (serial) or the mpirun prefix.
double lammps_rate(const std::string& dir, const std::string& launcher, const std::string& lmp,
                   int procs) {
  const std::string command = "cd " + dir + " && OMP_NUM_THREADS=1 " + launcher + " " + lmp +
                              " -in in.spinshear -log none -echo none > lammps.out 2>&1";
  if (std::system(command.c_str()) != 0) {
    std::cerr << "LAMMPS failed: " << command << "; see " << dir << "/lammps.out\n";
    std::exit(1);
  }
  const std::string content = read_file(dir + "/lammps.out");
  std::smatch match;
  const std::regex loop(
      R"(Loop time of ([0-9.eE+-]+) on ([0-9]+) procs for ([0-9]+) steps with ([0-9]+) atoms)");
  if (!std::regex_search(content, match, loop) || std::stoi(match[2]) != procs) {
    std::cerr << "could not read LAMMPS's loop time on " << procs << " procs; see " << dir
              << "/lammps.out\n";
    std::exit(1);
  }
  return std::stod(match[3]) * std::stod(match[4]) / std::stod(match[1]);
}

double our_rate(Simulation& sim, std::uint64_t steps) {
  const auto start = std::chrono::steady_clock::now();
  sim.advance(steps);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return static_cast<double>(steps) * static_cast<double>(sim.size()) / seconds;
}

struct Row {
  double nu;
  std::size_t n;
  std::uint64_t steps, lammps_steps;
  double one, two, lammps_one, lammps_two, load;
};
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 2.0;
  const std::string dir = argc > 2 ? argv[2] : "/tmp/spinshear-lammps";
  const std::string lmp = argc > 3 ? argv[3] : "lmp";
  const std::string mpirun =
      argc > 4 ? argv[4] : "mpirun -np 2 --allow-run-as-root --oversubscribe";
  std::system(("mkdir -p " + dir).c_str());
  fmt::print("machine: {}, {} logical CPUs; load average {:.2f} at the start; {}\n",
             command_output("lscpu | sed -n 's/^Model name: *//p'"), command_output("nproc"),
             load_average(), command_output("date -u '+%Y-%m-%d %H:%M UTC'"));
  fmt::print("{:>5} {:>8} {:>7} {:>7} | {:>10} {:>10} {:>5} | {:>10} {:>10} | {:>7} {:>7}\n", "nu",
             "N", "steps", "lmp st", "ss 1 thr", "ss 2 thr", "2/1", "LAMMPS 1", "LAMMPS -np2",
             "ss1/L1", "ss2/L2");
  std::fflush(stdout);
  std::vector<Row> rows;
  for (double nu : {0.1, 0.7, 0.8})
    for (double count : {1e3, 1e4, 1e5, 1e6}) {
      Scene s = spinshear::bench::reference_scene(2011);
      s.nu = nu;
      s.box = std::sqrt(count * M_PI / nu);
      Simulation sim(s);
      const auto n = static_cast<double>(sim.size());
      sim.advance(static_cast<std::uint64_t>(std::clamp(4e7 / n, 200.0, 20000.0)));
      write_lammps_data(sim, dir + "/state.data");
      const EngineState state = sim.save_state();
      Row row{nu, sim.size(), 0, 0, 0, 0, 0, 0, load_average()};
      row.steps = static_cast<std::uint64_t>(std::max(100.0, seconds * 1e8 / n));
      row.lammps_steps = std::max<std::uint64_t>(50, row.steps / 3);
      row.one = our_rate(sim, row.steps);
      sim.restore_state(state);
      sim.set_threads(2);
      row.two = our_rate(sim, row.steps);
      write_lammps_input(s, dir + "/state.data", dir + "/in.spinshear", row.lammps_steps, 0.3);
      row.lammps_one = lammps_rate(dir, "", lmp, 1);
      row.lammps_two = lammps_rate(dir, mpirun, lmp, 2);
      row.load = 0.5 * (row.load + load_average());
      fmt::print(
          "{:>5.1f} {:>8} {:>7} {:>7} | {:>10.3g} {:>10.3g} {:>5.2f} | {:>10.3g} {:>10.3g} | "
          "{:>7.2f} {:>7.2f}\n",
          nu, row.n, row.steps, row.lammps_steps, row.one, row.two, row.two / row.one,
          row.lammps_one, row.lammps_two, row.one / row.lammps_one, row.two / row.lammps_two);
      std::fflush(stdout);
      rows.push_back(row);
    }
  fmt::print("\nload average {:.2f} at the end. Markdown (particle-steps/s):\n\n", load_average());
  fmt::print(
      "| ν | N | spinshear 1 thread | 2 threads | 2/1 | LAMMPS serial | LAMMPS -np 2 | "
      "ss 1 / LAMMPS 1 | ss 2 / LAMMPS 2 | load |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    fmt::print(
        "| {:.1f} | {} | {:.3g} | {:.3g} | {:.2f} | {:.3g} | {:.3g} | {:.2f} | {:.2f} | {:.1f} |\n",
        r.nu, r.n, r.one, r.two, r.two / r.one, r.lammps_one, r.lammps_two, r.one / r.lammps_one,
        r.two / r.lammps_two, r.load);
  return 0;
}
