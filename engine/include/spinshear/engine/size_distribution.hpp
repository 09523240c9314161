#pragma once
// Disk sizes of a scene (physics.md §12): monodisperse (the seed: every radius a), bidisperse,
// uniform in r, or lognormal in r. The radii are a deterministic function of the scene: the
// count of each size, or the quantiles of the distribution, assigned to the ids in an order
// drawn from the seed, so that the realised area fraction does not scatter from seed to seed.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "spinshear/engine/parameter_spec.hpp"

namespace spinshear::engine {

/// `given`: the radii of an initial state (a LAMMPS data file), by id, kept as they are.
enum class SizeKind { monodisperse, bidisperse, uniform, lognormal, given };

struct SizeDistribution {
  SizeKind kind = SizeKind::monodisperse;
  double ratio = 1.4;         ///< bidisperse: r_big / r_small, the small radius being a
  double fraction = 0.5;      ///< bidisperse: number fraction of the small disks
  double min = 0.8;           ///< uniform: smallest radius [a]
  double max = 1.2;           ///< uniform: largest radius [a]
  double sigma = 0.2;         ///< lognormal: standard deviation of ln r; the mean radius is a
  std::vector<double> radii;  ///< given: the radius of each disk by id [a]

  bool monodisperse() const { return kind == SizeKind::monodisperse; }
  /// ⟨r²⟩ of the distribution [a²]: N = ν L² / (π ⟨r²⟩).
  double mean_square_radius() const;
  /// The largest radius of `count` disks of it [a].
  double max_radius(std::uint64_t count) const;
  /// The smallest radius of `count` disks of it [a] (for uniform: its lower bound).
  double min_radius(std::uint64_t count) const;
  bool operator==(const SizeDistribution& other) const;
};

/// The declared parameters of the distributions (the registry reads them from here).
namespace size_parameters {
inline constexpr ParameterSpec ratio{"ratio",
                                     "",
                                     1.4,
                                     Bound{1.0, false},
                                     Bound{4.0, false},
                                     "bidisperse: r_big / r_small (the small radius is a)"};
inline constexpr ParameterSpec fraction{"fraction",
                                        "",
                                        0.5,
                                        Bound{0.0, true},
                                        Bound{1.0, true},
                                        "bidisperse: number fraction of small disks"};
inline constexpr ParameterSpec min{
    "min", "a", 0.8, Bound{0.25, false}, Bound{4.0, false}, "uniform: smallest radius (min < max)"};
inline constexpr ParameterSpec max{
    "max", "a", 1.2, Bound{0.25, false}, Bound{4.0, false}, "uniform: largest radius"};
inline constexpr ParameterSpec sigma{"sigma",
                                     "",
                                     0.2,
                                     Bound{0.0, true},
                                     Bound{0.3, false},
                                     "lognormal: standard deviation of ln r (mean radius a)"};
}  // namespace size_parameters

/// The radii of an initial state as a distribution: monodisperse when every radius is a.
SizeDistribution given_sizes(std::vector<double> radii);

/// "monodisperse", "bidisperse", "uniform", "lognormal", "given".
std::string_view to_string(SizeKind kind);
/// The canonical text, e.g. "bidisperse,ratio=1.4,fraction=0.5" (17 significant digits where
/// a value needs them; the shortest text that reads back as the same double otherwise).
std::string to_string(const SizeDistribution& sizes);
/// Reads "kind,key=value,..." (or "kind=kind,key=value,...", the keys in any order): keys not
/// given keep their defaults ("given" is not read: an initial state gives it). Throws
/// SceneError ("size_distribution") naming the key and its allowed range.
SizeDistribution size_distribution_from_string(std::string_view text);
/// Throws SceneError ("size_distribution") for a value out of its declared range.
void validate(const SizeDistribution& sizes);

/// The radii of `count` disks, by id [a]: empty for a monodisperse distribution.
std::vector<double> disk_radii(const SizeDistribution& sizes, std::uint64_t count,
                               std::uint64_t seed);
/// Σ r_i² of those radii [a²], summed in a fixed order (independent of the seed).
double sum_square_radii(const SizeDistribution& sizes, std::uint64_t count);

}  // namespace spinshear::engine
