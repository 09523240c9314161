// The long comparison of a sheared spring state with LAMMPS gran/hooke/history (docs/engine.md,
// LAMMPS): disks of two sizes (1:1.4, half small), ν = 0.8, μ = 0.3, κ_t/κ_n = 2/7, γ̇ = 1e-3,
// both codes from the same exported state with zero history, a warm-up of strain 1 and a window
// of strain `window`; σ̃_+, p̃, T̃ (Bagnold units) with their block errors and whether each lies
// within 2σ + 5 % of LAMMPS's. Called by bench/lammps_stress.sh.
//
// Usage: lammps_stress [box, default 60] [window strain, default 10] [work dir] [lmp]
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "spinshear/engine/protocol.hpp"
#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/lammps_input.hpp"

namespace {
using namespace spinshear;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

int main(int argc, char** argv) {
  const double box = argc > 1 ? std::atof(argv[1]) : 60.0;
  const double window = argc > 2 ? std::atof(argv[2]) : 10.0;
  const std::string dir = argc > 3 ? argv[3] : "/tmp/spinshear-lammps-stress";
  const std::string lmp = argc > 4 ? argv[4] : "lmp";
  std::system(("mkdir -p " + dir).c_str());
  engine::Scene s;
  s.nu = 0.8;
  s.box = box;
  s.mu = 0.3;
  s.gamma_dot = 1e-3;
  s.tangential = "spring";
  s.sizes = engine::size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  s.seed = 2029;
  engine::Simulation placed(s);
  std::fprintf(stderr, "placed %zu disks; warming the state up (strain 1)\n", placed.size());
  placed.advance(engine::steps_for(1.0, -1, s, "warmup"));
  schema::Frame frame = schema::frame_of(placed);
  schema::Frame shifted = frame;  // LAMMPS's box streams at γ̇ y, ours at γ̇ (y − L/2)
  for (double& vx : shifted.particles.vx) vx += 0.5 * s.gamma_dot * s.box;
  {
    std::ofstream out(dir + "/state.data");
    schema::write_lammps_data(out, shifted, "sheared spring state");
  }
  engine::RunProtocol protocol;
  protocol.warmup_steps = engine::steps_for(1.0, -1, s, "warmup");
  protocol.measure_steps = engine::steps_for(window, -1, s, "measure");
  protocol.sample_interval = 100;
  protocol.gr_interval = 0;
  {
    std::ofstream in(dir + "/in.stress");
    in << schema::lammps_input(s, "state.data")
       << schema::lammps_stress_thermo(protocol.sample_interval) << "run " << protocol.total_steps()
       << "\n";
  }
  std::fprintf(stderr, "LAMMPS: %llu steps\n",
               static_cast<unsigned long long>(protocol.total_steps()));
  const auto lammps_start = std::chrono::steady_clock::now();
  if (std::system(("cd " + dir + " && OMP_NUM_THREADS=1 " + lmp +
                   " -in in.stress -log none -echo none > lammps.out 2>&1")
                      .c_str()) != 0) {
    std::cerr << "LAMMPS failed; see " << dir << "/lammps.out\n";
    return 1;
  }
  const double lammps_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - lammps_start).count();
  const auto rows = schema::read_lammps_thermo(read_file(dir + "/lammps.out"), 4);
  const double n = static_cast<double>(frame.particles.size());
  std::vector<double> temperature, pressure, sigma_plus;
  for (const auto& r : rows) {
    if (r[0] <= static_cast<double>(protocol.warmup_steps)) continue;
    temperature.push_back(r[1] * (n - 1.0) / n);  // LAMMPS: 2N − 2 degrees of freedom
    pressure.push_back(0.5 * (r[2] + r[3]));
    sigma_plus.push_back(-r[4]);
  }
  std::fprintf(stderr, "spinshear: %llu steps\n",
               static_cast<unsigned long long>(protocol.total_steps()));
  const auto ours_start = std::chrono::steady_clock::now();
  engine::Simulation sim(s, frame.particles);
  engine::Measurement measurement(sim);
  engine::run_protocol(sim, measurement, protocol);
  const double ours_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - ours_start).count();
  const engine::Summary summary = measurement.summary();
  const double bagnold = s.gamma_dot * s.gamma_dot;
  fmt::print(
      "bidisperse 1:1.4 (half small), nu = {}, mu = {}, spring 2/7, gamma_dot = {}, L = {}, "
      "N = {}, window strain {} after strain 1 (+1 of our own warm-up before the export)\n",
      s.nu, s.mu, s.gamma_dot, s.box, sim.size(), window);
  fmt::print(
      "\n| quantity | spinshear | LAMMPS gran/hooke/history | difference | 2σ + 5 % | within |\n"
      "|---|---|---|---|---|---|\n");
  bool all = true;
  auto row = [&](const char* what, const engine::BlockEstimate& ours,
                 const std::vector<double>& series) {
    const engine::BlockEstimate theirs = engine::block_average(series);
    const double sigma = std::hypot(ours.standard_error, theirs.standard_error);
    const double difference = ours.mean - theirs.mean;
    const double allowed = 2.0 * sigma + 0.05 * std::abs(theirs.mean);
    const bool within = std::abs(difference) <= allowed;
    all = all && within;
    fmt::print("| {} | {:.4g} ± {:.2g} | {:.4g} ± {:.2g} | {:+.3g} | {:.3g} | {} |\n", what,
               ours.mean / bagnold, ours.standard_error / bagnold, theirs.mean / bagnold,
               theirs.standard_error / bagnold, difference / bagnold, allowed / bagnold,
               within ? "yes" : "no");
  };
  row("σ̃_+", summary[engine::Observable::sigma_plus], sigma_plus);
  row("p̃", summary[engine::Observable::pressure], pressure);
  row("T̃", summary[engine::Observable::T_t], temperature);
  fmt::print("\nwall clock: spinshear {:.1f} s, LAMMPS {:.1f} s (serial)\n", ours_seconds,
             lammps_seconds);
  return all ? 0 : 1;
}
