#include "spinshear/schema/lammps_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>
#include <ostream>
#include <sstream>
#include <vector>

#include "spinshear/engine/scene.hpp"
#include "spinshear/schema/numbers.hpp"

namespace spinshear::schema {

namespace {

// The radii a disk may have [a]: the range the engine declares for the uniform kind's bounds.
constexpr double kSmallestRadius = engine::size_parameters::min.lower->value;
constexpr double kLargestRadius = engine::size_parameters::min.upper->value;

constexpr double kPi = 3.14159265358979323846;  // LAMMPS's MY_PI

}  // namespace

double lammps_unit_mass_density() {
  return lammps_mass_density(engine::kRadius);
}

double lammps_mass_density(double radius) {
  // LAMMPS (AtomVecSphere::data_atom_post): rmass = density, then
  // rmass *= 4.0*MY_PI/3.0 * r*r*r with r = 0.5 * diameter.
  const double r = 0.5 * (2.0 * radius);
  const double volume = 4.0 * kPi / 3.0 * r * r * r;
  const double mass = engine::disk_mass(radius);
  double density = mass / volume;
  for (int k = 0; k < 4 && density * volume != mass; ++k)
    density = std::nextafter(density, density * volume > mass ? 0.0 : 1e300);
  return density;
}

double lammps_tilt(double offset, double length) {
  return offset >= 0.5 * length ? offset - length : offset;
}

double position_in_tilted_cell(double x, double y, double tilt, double length) {
  return x - length * std::floor((x - tilt * y / length) / length);
}

void write_lammps_data(std::ostream& out, const Frame& frame, const std::string& title) {
  const engine::Particles& p = frame.particles;
  const double length = frame.box;
  const double tilt = lammps_tilt(frame.offset, length);
  out << title << "\n\n"
      << p.size() << " atoms\n1 atom types\n\n"
      << "0 " << shortest(length) << " xlo xhi\n0 " << shortest(length) << " ylo yhi\n"
      << "-0.5 0.5 zlo zhi\n";
  if (tilt != 0.0) out << shortest(tilt) << " 0 0 xy xz yz\n";
  out << "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out << i + 1 << " 1 " << shortest(2.0 * p.radius_of(i)) << " "
        << shortest(lammps_mass_density(p.radius_of(i))) << " "
        << shortest(position_in_tilted_cell(p.x[i], p.y[i], tilt, length)) << " "
        << shortest(p.y[i]) << " 0\n";
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out << i + 1 << " " << shortest(p.vx[i]) << " " << shortest(p.vy[i]) << " 0 0 0 "
        << shortest(p.omega[i]) << "\n";
}

void write_lammps_dump(std::ostream& out, const Frame& frame, bool triclinic) {
  const engine::Particles& p = frame.particles;
  const double length = frame.box;
  const double tilt = triclinic ? lammps_tilt(frame.offset, length) : 0.0;
  out << "ITEM: TIMESTEP\n" << frame.step << "\nITEM: NUMBER OF ATOMS\n" << p.size() << "\n";
  if (triclinic) {
    // Dump bounds enclose the tilted cell: xlo + min(0, xy), xhi + max(0, xy).
    out << "ITEM: BOX BOUNDS xy xz yz pp pp pp\n"
        << shortest(std::min(0.0, tilt)) << " " << shortest(length + std::max(0.0, tilt)) << " "
        << shortest(tilt) << "\n0 " << shortest(length) << " 0\n-0.5 0.5 0\n";
  } else {
    out << "ITEM: BOX BOUNDS pp pp pp\n0 " << shortest(length) << "\n0 " << shortest(length)
        << "\n-0.5 0.5\n";
  }
  out << "ITEM: ATOMS id type x y z vx vy vz omegaz radius mass\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out << i + 1 << " 1 " << shortest(position_in_tilted_cell(p.x[i], p.y[i], tilt, length)) << " "
        << shortest(p.y[i]) << " 0 " << shortest(p.vx[i]) << " " << shortest(p.vy[i]) << " 0 "
        << shortest(p.omega[i]) << " " << shortest(p.radius_of(i)) << " " << shortest(p.mass_of(i))
        << "\n";
}

void write_extxyz(std::ostream& out, const Frame& frame) {
  const engine::Particles& p = frame.particles;
  const double length = frame.box;
  const double tilt = lammps_tilt(frame.offset, length);
  const std::string l = shortest(length);
  out << p.size() << "\n"
      << "Lattice=\"" << l << " 0 0 " << shortest(tilt) << " " << l
      << " 0 0 0 2\" Origin=\"0 0 -1\" "
      << "pbc=\"T T F\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:omegaz:R:1:mass:R:1 "
      << "step=" << frame.step << " Time=" << shortest(frame.time)
      << " strain=" << shortest(frame.strain) << " lees_edwards_offset=" << shortest(frame.offset)
      << "\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out << "X " << shortest(position_in_tilted_cell(p.x[i], p.y[i], tilt, length)) << " "
        << shortest(p.y[i]) << " 0 " << shortest(p.vx[i]) << " " << shortest(p.vy[i]) << " 0 "
        << shortest(p.radius_of(i)) << " " << shortest(p.omega[i]) << " " << shortest(p.mass_of(i))
        << "\n";
}

// ------------------------------------------------------------------------------------------
// Reading

namespace {

// Section keywords of a LAMMPS data file (read_data): a line that is one of these starts a
// section; everything before the first one is the header.
const char* const kSections[] = {"Atoms",
                                 "Velocities",
                                 "Masses",
                                 "Ellipsoids",
                                 "Lines",
                                 "Triangles",
                                 "Bodies",
                                 "Bonds",
                                 "Angles",
                                 "Dihedrals",
                                 "Impropers",
                                 "Pair Coeffs",
                                 "PairIJ Coeffs",
                                 "Bond Coeffs",
                                 "Angle Coeffs",
                                 "Dihedral Coeffs",
                                 "Improper Coeffs",
                                 "BondBond Coeffs",
                                 "BondAngle Coeffs",
                                 "MiddleBondTorsion Coeffs",
                                 "EndBondTorsion Coeffs",
                                 "AngleTorsion Coeffs",
                                 "AngleAngleTorsion Coeffs",
                                 "BondBond13 Coeffs",
                                 "AngleAngle Coeffs"};

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> split(const std::string& text) {
  std::istringstream in(text);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

class Reader {
 public:
  explicit Reader(const std::filesystem::path& file) : file_(file) {}

  [[noreturn]] void fail(std::size_t line, const std::string& message) const {
    throw InterchangeError(file_.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " +
                           message);
  }
  double number(const std::string& token, std::size_t line, const std::string& what) const {
    double value = 0;
    const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
    if (result.ec != std::errc() || result.ptr != token.data() + token.size() ||
        !std::isfinite(value))
      fail(line, what + " '" + token + "' is not a finite number");
    return value;
  }
  std::int64_t integer(const std::string& token, std::size_t line, const std::string& what) const {
    std::int64_t value = 0;
    const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
    if (result.ec != std::errc() || result.ptr != token.data() + token.size())
      fail(line, what + " '" + token + "' is not an integer");
    return value;
  }

 private:
  std::filesystem::path file_;
};

std::string fnv1a(const std::string& bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", hash);
}

struct AtomLine {
  std::int64_t id = 0;
  std::size_t line = 0;
  double diameter = 0, x = 0, y = 0, z = 0;
};

// The most overlapping pair (periodic square box), by cells of side ≥ 2 r_max.
struct WorstOverlap {
  double overlap = 0;
  std::size_t i = 0, j = 0;
};

WorstOverlap worst_overlap(const engine::Particles& p, double length) {
  const std::size_t n = p.size();
  // Cells of side >= the largest diameter, and no more cells than disks: their number follows the
  // disks, not the box, so that a huge box (L = 2^33 in a 3 kB file) neither overflows cells^2 nor
  // allocates it.
  const double by_box = std::floor(length / (2.0 * p.max_radius()));
  const double by_disks = std::ceil(std::sqrt(static_cast<double>(n)));
  std::size_t cells = static_cast<std::size_t>(std::min(by_box, std::max(by_disks, 1.0)));
  if (cells < 3) cells = 1;  // then the one cell holds everything
  const double cell_size = length / static_cast<double>(cells);
  std::vector<std::vector<std::uint32_t>> members(cells * cells);
  auto cell_of = [&](double v) {
    return std::min(cells - 1, static_cast<std::size_t>(v / cell_size));
  };
  for (std::size_t i = 0; i < n; ++i)
    members[cell_of(p.y[i]) * cells + cell_of(p.x[i])].push_back(static_cast<std::uint32_t>(i));
  WorstOverlap worst;
  auto periodic = [length](double d) { return d - length * std::round(d / length); };
  const long span = cells == 1 ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const long cx = static_cast<long>(cell_of(p.x[i])), cy = static_cast<long>(cell_of(p.y[i]));
    const long c = static_cast<long>(cells);
    for (long oy = -span; oy <= span; ++oy)
      for (long ox = -span; ox <= span; ++ox) {
        const std::size_t k = static_cast<std::size_t>(((cy + oy + c) % c) * c + (cx + ox + c) % c);
        for (std::uint32_t j : members[k]) {
          if (j <= i) continue;
          const double dx = periodic(p.x[j] - p.x[i]), dy = periodic(p.y[j] - p.y[i]);
          const double overlap = p.radius_of(i) + p.radius_of(j) - std::sqrt(dx * dx + dy * dy);
          if (overlap > worst.overlap) worst = {overlap, i, j};
        }
      }
  }
  return worst;
}

}  // namespace

ImportedPacking read_lammps_data(const std::filesystem::path& file, double overlap_tolerance) {
  const Reader reader(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) reader.fail(0, "cannot open the file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> lines;
  {
    std::istringstream text(bytes);
    for (std::string line; std::getline(text, line);) lines.push_back(line);
  }

  // Header: everything between the title (line 1) and the first section keyword.
  std::int64_t atoms = -1;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  bool have_x = false, have_y = false;
  std::size_t k = 1;
  auto section_of = [](const std::string& stripped) -> std::string {
    for (const char* name : kSections)
      if (stripped == name) return name;
    return "";
  };
  for (; k < lines.size(); ++k) {
    const std::string stripped = trim(lines[k].substr(0, lines[k].find('#')));
    if (stripped.empty()) continue;
    if (!section_of(stripped).empty()) break;
    const std::size_t number = k + 1;
    const std::vector<std::string> t = split(stripped);
    auto ends_with = [&](std::initializer_list<const char*> words) {
      if (t.size() < words.size()) return false;
      std::size_t at = t.size() - words.size();
      for (const char* w : words)
        if (t[at++] != w) return false;
      return true;
    };
    if (ends_with({"atoms"}) && t.size() == 2) {
      atoms = reader.integer(t[0], number, "the atom count");
    } else if (ends_with({"xlo", "xhi"}) && t.size() == 4) {
      xlo = reader.number(t[0], number, "xlo");
      xhi = reader.number(t[1], number, "xhi");
      have_x = true;
    } else if (ends_with({"ylo", "yhi"}) && t.size() == 4) {
      ylo = reader.number(t[0], number, "ylo");
      yhi = reader.number(t[1], number, "yhi");
      have_y = true;
    } else if (ends_with({"zlo", "zhi"}) && t.size() == 4) {
      reader.number(t[0], number, "zlo");
      reader.number(t[1], number, "zhi");
    } else if (ends_with({"xy", "xz", "yz"}) && t.size() == 6) {
      const double xy = reader.number(t[0], number, "xy");
      const double xz = reader.number(t[1], number, "xz");
      const double yz = reader.number(t[2], number, "yz");
      if (xy != 0.0 || xz != 0.0 || yz != 0.0)
        reader.fail(number, "the box is tilted (xy xz yz = " + t[0] + " " + t[1] + " " + t[2] +
                                "): a run starts from an unsheared square box, tilt 0");
    }
    // Other header lines (atom types, bonds, ...) say nothing about the disks.
  }
  if (atoms < 0) reader.fail(0, "no 'N atoms' line in the header");
  if (!have_x || !have_y) reader.fail(0, "the header lacks the 'xlo xhi' or 'ylo yhi' line");
  const double length = xhi - xlo;
  if (!(length > 0)) reader.fail(0, "xhi must be above xlo");
  if (yhi - ylo != length)
    reader.fail(0, "the box is not square: xhi - xlo = " + shortest(length) +
                       ", yhi - ylo = " + shortest(yhi - ylo) + " (spinshear shears an L x L box)");

  // Sections.
  std::vector<AtomLine> atom_lines;
  std::map<std::int64_t, std::size_t> index_of_id;
  std::vector<std::array<double, 3>> velocities;  // vx, vy, omega by atom index
  bool have_atoms = false, have_velocities = false;
  while (k < lines.size()) {
    const std::string header = lines[k];
    const std::string name = section_of(trim(header.substr(0, header.find('#'))));
    const std::size_t header_line = k + 1;
    ++k;
    // The section's lines: up to the next section keyword.
    std::vector<std::pair<std::size_t, std::vector<std::string>>> rows;
    for (; k < lines.size(); ++k) {
      const std::string stripped = trim(lines[k].substr(0, lines[k].find('#')));
      if (stripped.empty()) continue;
      if (!section_of(stripped).empty()) break;
      rows.push_back({k + 1, split(stripped)});
    }
    if (name == "Atoms") {
      const auto hash = header.find('#');
      const std::string style = hash == std::string::npos ? "" : trim(header.substr(hash + 1));
      if (!style.empty() && style != "sphere")
        reader.fail(header_line, "atom_style " + style +
                                     ": only atom_style sphere (Atoms # sphere) describes disks "
                                     "with a diameter");
      for (const auto& [number, t] : rows) {
        if (t.size() != 7 && t.size() != 10)
          reader.fail(number,
                      "an atom_style sphere line has 7 or 10 columns (id type diameter "
                      "density x y z [ix iy iz]), this one " +
                          std::to_string(t.size()));
        AtomLine a;
        a.line = number;
        a.id = reader.integer(t[0], number, "the atom id");
        a.diameter = reader.number(t[2], number, "the diameter");
        reader.number(t[3], number, "the density");
        a.x = reader.number(t[4], number, "x");
        a.y = reader.number(t[5], number, "y");
        a.z = reader.number(t[6], number, "z");
        if (!(a.diameter >= 2.0 * kSmallestRadius && a.diameter <= 2.0 * kLargestRadius))
          reader.fail(number, "atom " + t[0] + " has diameter " + t[2] +
                                  ": spinshear's disks have diameters in [" +
                                  shortest(2.0 * kSmallestRadius) + ", " +
                                  shortest(2.0 * kLargestRadius) + "] (radii in [" +
                                  shortest(kSmallestRadius) + ", " + shortest(kLargestRadius) +
                                  "] a)");
        if (a.z != 0.0)
          reader.fail(number, "atom " + t[0] + " has z = " + t[6] +
                                  ": the packing must be 2D (every z = 0)");
        if (!index_of_id.emplace(a.id, atom_lines.size()).second)
          reader.fail(number, "atom id " + t[0] + " appears twice");
        atom_lines.push_back(a);
      }
      have_atoms = true;
    } else if (name == "Velocities") {
      have_velocities = true;
      if (!have_atoms) reader.fail(header_line, "the Velocities section comes before Atoms");
      velocities.assign(atom_lines.size(), {0.0, 0.0, 0.0});
      std::vector<bool> seen(atom_lines.size(), false);
      for (const auto& [number, t] : rows) {
        if (t.size() != 7)
          reader.fail(number,
                      "an atom_style sphere velocity line has 7 columns (id vx vy vz "
                      "wx wy wz), this one " +
                          std::to_string(t.size()));
        const auto it = index_of_id.find(reader.integer(t[0], number, "the atom id"));
        if (it == index_of_id.end()) reader.fail(number, "velocity of an unknown atom " + t[0]);
        if (seen[it->second]) reader.fail(number, "atom " + t[0] + " has two velocity lines");
        seen[it->second] = true;
        const double vz = reader.number(t[3], number, "vz");
        const double wx = reader.number(t[4], number, "wx");
        const double wy = reader.number(t[5], number, "wy");
        if (vz != 0.0 || wx != 0.0 || wy != 0.0)
          reader.fail(number, "atom " + t[0] + " moves out of the plane (vz wx wy = " + t[3] + " " +
                                  t[4] + " " + t[5] + "): the packing must be 2D");
        velocities[it->second] = {reader.number(t[1], number, "vx"),
                                  reader.number(t[2], number, "vy"),
                                  reader.number(t[6], number, "wz")};
      }
      if (std::find(seen.begin(), seen.end(), false) != seen.end())
        reader.fail(header_line, "the Velocities section lacks some atoms");
    }
  }
  if (!have_atoms) reader.fail(0, "no Atoms section");
  if (static_cast<std::int64_t>(atom_lines.size()) != atoms)
    reader.fail(0, "the header says " + std::to_string(atoms) + " atoms, the Atoms section has " +
                       std::to_string(atom_lines.size()));

  ImportedPacking packing;
  packing.box = length;
  packing.has_velocities = have_velocities;
  packing.hash = fnv1a(bytes);
  engine::Particles& p = packing.particles;
  p.resize(atom_lines.size());
  auto wrap = [length](double v) {
    if (v >= 0.0 && v < length) return v;  // the usual case stays bit for bit
    v -= length * std::floor(v / length);
    return v >= length ? 0.0 : v;
  };
  // Radii only when the disks are not all of radius a (the seed's disks keep none).
  bool sized = false;
  for (const AtomLine& a : atom_lines) sized = sized || a.diameter != 2.0 * engine::kRadius;
  if (sized) p.radius.resize(atom_lines.size());
  std::size_t i = 0;
  for (const auto& [id, index] : index_of_id) {  // by id
    const AtomLine& a = atom_lines[index];
    if (sized) p.radius[i] = 0.5 * a.diameter;
    p.x[i] = wrap(a.x - xlo);
    p.y[i] = wrap(a.y - ylo);
    if (have_velocities) {
      p.vx[i] = velocities[index][0];
      p.vy[i] = velocities[index][1];
      p.omega[i] = velocities[index][2];
    }
    ++i;
  }
  const WorstOverlap worst = worst_overlap(p, length);
  if (worst.overlap > overlap_tolerance) {
    auto id_at = [&](std::size_t sorted) { return std::next(index_of_id.begin(), sorted)->first; };
    reader.fail(0, "atoms " + std::to_string(id_at(worst.i)) + " and " +
                       std::to_string(id_at(worst.j)) + " overlap by " + shortest(worst.overlap) +
                       " a, more than the tolerance of " + shortest(overlap_tolerance) + " a");
  }
  return packing;
}

}  // namespace spinshear::schema
