#include "spinshear/schema/lammps_input.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "spinshear/engine/laws/hertz.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::schema {

double tsuji_restitution_for(double alpha) {
  auto polynomial = [](double c) {
    return 1.2728 - 4.2783 * c + 11.087 * c * c - 22.348 * c * c * c + 27.467 * std::pow(c, 4) -
           18.022 * std::pow(c, 5) + 4.8218 * std::pow(c, 6);
  };
  double low = 0.0, high = 1.0;  // the polynomial falls from 1.27 to 3e-4 on [0, 1]
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (low + high);
    (polynomial(mid) > alpha ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

namespace {

// LAMMPS's pair style (and its coefficients) for the scene's laws, at k_n = 1 and no damping
// but Tsuji's.
std::string pair_style(const engine::Scene& s) {
  if (s.tangential == "spring" && (s.normal == "hertz" || s.normal == "hooke"))
    return "pair_style gran/" + s.normal + "/history 1.0 " + exact(s.tangential_stiffness) +
           " 0.0 0.0 " + exact(s.mu) + " 0\npair_coeff * *\n";
  if (s.normal == "hertz" && s.tangential == "coulomb" && s.mu == 0.0)
    return "pair_style granular\npair_coeff * * hertz 1.0 " +
           exact(tsuji_restitution_for(engine::hertz_damping_coefficient(s.restitution))) +
           " damping tsuji tangential linear_nohistory 0.0 0.0\n";
  throw std::invalid_argument("no LAMMPS pair style is written for the laws " + s.normal + " and " +
                              s.tangential);
}

}  // namespace

std::string lammps_input(const engine::Scene& scene, const std::string& data_file) {
  const bool shear = scene.gamma_dot != 0.0;
  std::string script =
      "units lj\ndimension 2\natom_style sphere\nboundary p p p\ncomm_modify vel yes\n";
  if (shear) script += "box tilt large\n";
  script += "read_data " + data_file + "\n" + pair_style(scene) +
            "neighbor 0.3 bin\nneigh_modify delay 0 every 1 check yes\ntimestep " +
            exact(scene.dt) + "\nfix integrate all nve/sphere disc\n";
  if (shear)
    script += "fix shear all deform 1 xy erate " + exact(scene.gamma_dot) + " remap v flip yes\n";
  return script + "fix plane all enforce2d\n";
}

std::string lammps_stress_thermo(std::uint64_t interval) {
  return "compute peculiar all temp/deform\ncompute stress all pressure peculiar\n"
         "thermo_style custom step c_peculiar c_stress[1] c_stress[2] c_stress[4]\n"
         "thermo_modify norm no format float %.17g\nthermo " +
         std::to_string(interval) + "\n";
}

std::vector<std::vector<double>> read_lammps_thermo(const std::string& text, std::size_t columns) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  bool table = false;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(' ') != std::string::npos &&
        line.compare(line.find_first_not_of(' '), 4, "Step") == 0) {
      table = true;
      continue;
    }
    if (line.rfind("Loop time", 0) == 0) table = false;
    if (!table) continue;
    std::istringstream row(line);
    std::vector<double> values;
    double v = 0;
    while (row >> v) values.push_back(v);
    if (values.size() == columns + 1) rows.push_back(values);
  }
  return rows;
}

}  // namespace spinshear::schema
