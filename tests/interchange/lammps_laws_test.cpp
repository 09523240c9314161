// The contact laws of physics.md §12 against the real LAMMPS on an exported state of disks of two
// sizes: Hertz with the spring (gran/hertz/history), Hooke with the spring (gran/hooke/history)
// and Hertz with Tsuji's dashpot (pair granular ... damping tsuji), their forces and torques to
// 1e-12 relative at the start (zero history), after one step and after 100 steps; and a sheared
// spring state whose stresses and temperature agree with gran/hooke/history's within their
// errors (docs/engine.md, LAMMPS; the long comparison is bench/lammps_stress.sh).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "spinshear/engine/laws/hertz.hpp"
#include "spinshear/engine/protocol.hpp"
#include "spinshear/engine/simulation.hpp"
#include "spinshear/schema/lammps_files.hpp"
#include "spinshear/schema/lammps_input.hpp"
#include "support/lammps.hpp"
#include "support/temp_dir.hpp"
#include "support/test_names.hpp"

namespace spinshear::schema {
namespace {

using test_support::read_text;
using test_support::run_lammps;
using test_support::TempDir;

engine::Scene two_sizes(const char* normal, const char* tangential, double restitution, double mu) {
  engine::Scene s;
  s.nu = 0.8;
  s.box = 20.0;
  s.mu = mu;
  s.gamma_dot = 0.0;
  s.normal = normal;
  s.tangential = tangential;
  s.restitution = restitution;
  s.sizes = engine::size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  s.velocity_noise = 0.2;
  s.seed = 9;
  return s;
}

struct Agreement {
  double worst_relative = 0, worst_absolute = 0;
  std::size_t loaded = 0;
};

// Forces and torques of every disk: relative to the disk's own |F| (|τ|) where it carries a
// thousandth of the largest, absolute below.
Agreement compare(const engine::Particles& p, const std::vector<std::vector<double>>& lammps) {
  Agreement a;
  double largest = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    largest = std::max(largest, std::hypot(p.fx[i], p.fy[i]));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double difference = std::hypot(lammps[i][0] - p.fx[i], lammps[i][1] - p.fy[i]);
    const double force = std::hypot(p.fx[i], p.fy[i]);
    const double torque_difference = std::abs(lammps[i][2] - p.torque[i]);
    a.worst_absolute = std::max({a.worst_absolute, difference, torque_difference});
    if (force > 1e-3 * largest) {
      a.worst_relative = std::max(a.worst_relative, difference / force);
      if (std::abs(p.torque[i]) > 1e-3 * largest)
        a.worst_relative = std::max(a.worst_relative, torque_difference / std::abs(p.torque[i]));
      ++a.loaded;
    }
  }
  return a;
}

struct LawCase {
  const char* name;
  const char* normal;
  const char* tangential;
  double restitution, mu;
};

void PrintTo(const LawCase& c, std::ostream* out) {
  *out << c.normal << " and " << c.tangential << ", e " << c.restitution << ", mu " << c.mu;
}

class LammpsLaws : public ::testing::TestWithParam<LawCase> {};

TEST_P(LammpsLaws, ForcesAgreeAtTheStartAfterOneStepAndAfter100) {
  const LawCase& c = GetParam();
  const engine::Scene scene = two_sizes(c.normal, c.tangential, c.restitution, c.mu);
  engine::Simulation placed(scene);
  placed.advance(1500);  // contacts with their overlaps
  const Frame frame = frame_of(placed);
  TempDir dir;
  {
    std::ofstream out(dir / "state.data");
    write_lammps_data(out, frame, "laws check");
  }
  run_lammps(dir, lammps_input(scene, "state.data") +
                      "dump forces all custom 1 forces.dump id fx fy tqz\n"
                      "dump_modify forces sort id format float %.17g\nrun 100\n");
  const auto lammps = test_support::read_dump_steps(read_text(dir / "forces.dump"));
  ASSERT_EQ(lammps.size(), 101u);

  // The same state from zero history, as LAMMPS starts it.
  engine::Simulation sim(scene, frame.particles);
  std::size_t contacts = 0;
  for (const std::uint64_t step : {0u, 1u, 100u}) {
    sim.advance(step - sim.step_count());
    const Agreement a = compare(sim.particles(), lammps.at(step));
    std::cout << c.name << " step " << step << ": max relative |dF|, |dtau| = " << a.worst_relative
              << " over " << a.loaded << " loaded disks, max absolute " << a.worst_absolute << "\n";
    ::testing::Test::RecordProperty(std::string("max_relative_step_") + std::to_string(step),
                                    std::to_string(a.worst_relative));
    EXPECT_LT(a.worst_relative, 1e-12) << c.name << " at step " << step;
    EXPECT_LT(a.worst_absolute, 1e-12) << c.name << " at step " << step;
    EXPECT_GT(a.loaded, sim.size() / 4);
    contacts += sim.contact_history().touching().size();
  }
  if (std::string(c.tangential) == "spring") {
    EXPECT_GT(contacts, 50u) << "springs in contact";
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, LammpsLaws,
                         ::testing::Values(LawCase{"hertz_spring", "hertz", "spring", 1.0, 0.3},
                                           LawCase{"hooke_spring", "hooke", "spring", 1.0, 0.3},
                                           LawCase{"hertz_tsuji", "hertz", "coulomb", 0.7, 0.0}),
                         test_support::by_name);

// A sheared state of two sizes with the spring law, ν = 0.8, μ = 0.3, from the same exported
// state in both codes (zero history): σ̃_+, p̃ and T̃ agree within 2σ + 5 % (a small box and a
// short window: the long comparison is bench/lammps_stress.sh).
TEST(LammpsLaws, AShearedSpringStateHasLammpsStressesAndTemperature) {
  engine::Scene s;
  s.nu = 0.8;
  s.box = 24.0;
  s.mu = 0.3;
  s.gamma_dot = 1e-3;
  s.tangential = "spring";
  s.sizes = engine::size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  s.seed = 17;
  engine::Simulation placed(s);
  placed.advance(engine::steps_for(1.0, -1, s, "warmup"));
  Frame frame = frame_of(placed);
  // LAMMPS's deforming box streams at γ̇ y (its lower edge at rest), ours at γ̇ (y − L/2):
  // the same state in LAMMPS's frame moves by γ̇ L/2 along x (Galilean invariance).
  Frame shifted = frame;
  for (double& vx : shifted.particles.vx) vx += 0.5 * s.gamma_dot * s.box;
  TempDir dir;
  {
    std::ofstream out(dir / "state.data");
    write_lammps_data(out, shifted, "sheared spring state");
  }
  engine::RunProtocol protocol;
  protocol.warmup_steps = engine::steps_for(0.5, -1, s, "warmup");
  protocol.measure_steps = engine::steps_for(4.0, -1, s, "measure");
  protocol.sample_interval = 100;
  protocol.gr_interval = 0;
  const std::string out = run_lammps(
      dir, lammps_input(s, "state.data") + lammps_stress_thermo(protocol.sample_interval) + "run " +
               std::to_string(protocol.total_steps()) + "\n");
  const auto rows = read_lammps_thermo(out, 4);
  ASSERT_GT(rows.size(), protocol.total_steps() / protocol.sample_interval);

  // LAMMPS: T over 2N − 2 degrees of freedom; ours T_t = Σ m C² / 2N.
  const double n = static_cast<double>(frame.particles.size());
  std::vector<double> temperature, pressure, sigma_plus;
  for (const auto& r : rows) {
    if (r[0] <= static_cast<double>(protocol.warmup_steps)) continue;
    temperature.push_back(r[1] * (n - 1.0) / n);
    pressure.push_back(0.5 * (r[2] + r[3]));
    sigma_plus.push_back(-r[4]);
  }
  engine::Simulation sim(s, frame.particles);
  engine::Measurement measurement(sim);
  ASSERT_TRUE(engine::run_protocol(sim, measurement, protocol));
  const engine::Summary ours = measurement.summary();
  const double bagnold = s.gamma_dot * s.gamma_dot;
  auto check = [&](const char* what, const engine::BlockEstimate& ours_estimate,
                   const std::vector<double>& series) {
    const engine::BlockEstimate theirs = engine::block_average(series);
    const double sigma = std::hypot(ours_estimate.standard_error, theirs.standard_error);
    std::cout << what << ": spinshear " << ours_estimate.mean / bagnold << " +- "
              << ours_estimate.standard_error / bagnold << ", LAMMPS " << theirs.mean / bagnold
              << " +- " << theirs.standard_error / bagnold << " (Bagnold units)\n";
    EXPECT_LT(std::abs(ours_estimate.mean - theirs.mean),
              2.0 * sigma + 0.05 * std::abs(theirs.mean))
        << what;
    EXPECT_GT(theirs.mean, 0.0) << what;
  };
  check("sigma_plus", ours[engine::Observable::sigma_plus], sigma_plus);
  check("pressure", ours[engine::Observable::pressure], pressure);
  check("T_t", ours[engine::Observable::T_t], temperature);
}

}  // namespace
}  // namespace spinshear::schema
