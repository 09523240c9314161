// Runs the reference scene in spinshear and in LAMMPS from the same state, one core each,
// and prints both rates and their ratio. Called by bench/compare_lammps.sh.
//
// The scene: ν = 0.7, μ = 0.3, γ̇ = 1e-3, τ̃ = 0, L = 200 (N = 8913), Δt = 0.01. LAMMPS:
// pair gran/hooke with k_n = 1, no normal damping, tangential damping m_eff γ_t = m*/Δt so
// that its cap min(μ F_n, m_eff γ_t |v_t|) is our capped rule; fix nve/sphere disc;
// fix deform xy erate remap v (Lees–Edwards); fix enforce2d.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>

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
}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t steps = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 20000;
  const std::string dir = argc > 2 ? argv[2] : "/tmp/spinshear-lammps";
  const std::string lmp = argc > 3 ? argv[3] : "lmp";
  std::system(("mkdir -p " + dir).c_str());

  const Scene s = spinshear::bench::reference_scene(2011);
  Simulation sim(s);
  std::fprintf(stderr, "warming up 20000 steps from the lattice start ...\n");
  sim.advance(20000);
  write_lammps_data(sim, dir + "/state.data");

  const auto start = std::chrono::steady_clock::now();
  sim.advance(steps);
  const double ours =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double our_rate = static_cast<double>(steps) * static_cast<double>(sim.size()) / ours;

  double best_rate = 0, best_skin = 0;
  for (double skin : {0.3, 0.4}) {
    write_lammps_input(s, dir + "/state.data", dir + "/in.spinshear", steps, skin);
    const std::string command = "cd " + dir + " && OMP_NUM_THREADS=1 " + lmp +
                                " -in in.spinshear -log none -echo none > lammps.out 2>&1";
    if (std::system(command.c_str()) != 0) {
      std::cerr << "LAMMPS failed; see " << dir << "/lammps.out\n";
      return 1;
    }
    std::ifstream log(dir + "/lammps.out");
    std::stringstream text;
    text << log.rdbuf();
    std::smatch match;
    const std::string content = text.str();
    if (!std::regex_search(
            content, match,
            std::regex(
                R"(Loop time of ([0-9.eE+-]+) on 1 procs for ([0-9]+) steps with ([0-9]+) atoms)"))) {
      std::cerr << "could not read LAMMPS's loop time; see " << dir << "/lammps.out\n";
      return 1;
    }
    const double seconds = std::stod(match[1]);
    const double rate = static_cast<double>(steps) * std::stod(match[3]) / seconds;
    std::printf("LAMMPS skin %.1f: %.3f s for %llu steps, %.3g atom-steps/s\n", skin, seconds,
                static_cast<unsigned long long>(steps), rate);
    if (rate > best_rate) {
      best_rate = rate;
      best_skin = skin;
    }
  }
  std::printf("\n%-28s %14s\n", "code (1 core)", "particle-steps/s");
  std::printf("%-28s %14.3g\n", "spinshear (skin 0.3)", our_rate);
  const std::string label = fmt::format("LAMMPS gran/hooke (skin {:.1f})", best_skin);
  std::printf("%-28s %14.3g\n", label.c_str(), best_rate);
  std::printf("ratio spinshear / LAMMPS: %.2f  (N = %zu, %llu steps each, same state)\n",
              our_rate / best_rate, sim.size(), static_cast<unsigned long long>(steps));
  return 0;
}
