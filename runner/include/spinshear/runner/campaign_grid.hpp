#pragma once
// A campaign file as the reader leaves it, before any run exists: the [scene] settings, the grid
// blocks and the overrides, every value with the place it came from. From them the grid
// expansion (a pure function, tested without TOML) makes every grid point's settings.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/run_spec.hpp"

namespace spinshear::runner::campaign_file {

/// Where a value was written: its line and the dotted path of its key.
struct Origin {
  std::uint32_t line = 0;
  std::string key;
};

template <class T>
struct Sourced {
  T value{};
  Origin origin;
};

/// The settings of a run: [scene] gives the defaults, an axis value or an override replaces a
/// parameter (by its registry name, schema/parameters.hpp).
struct Settings {
  std::map<std::string, Sourced<schema::ParameterValue>> values;
  std::optional<Sourced<std::uint64_t>> replicas;  ///< an override's replicas

  const Sourced<schema::ParameterValue>* find(const std::string& name) const;
  void set_real(const std::string& name, double value, const Origin& origin);
};

/// `top` over `base`: one form of a window or of the torque replaces the other form.
void merge(Settings& base, const Settings& top);

/// The keys that may be grid axes and `where` keys, in the order of the expansion: every
/// identity parameter of the registry that a campaign may set and that takes a number or a name
/// (not a file, not a record flag), ν, μ, γ̇ and the torque first, then the registry's order.
const std::vector<std::string>& axes();
bool is_axis(const std::string& key);
/// ν, μ, γ̇, τ̃, τ̃/γ̇²: the coordinates of every grid point (the registry's `axis`), which an
/// override may not set.
bool is_point_coordinate(const std::string& key);

struct AxisValue {
  schema::ParameterValue value;
  Origin origin;
};

struct Axis {
  std::string name;
  Origin origin;
  std::vector<AxisValue> values;
};

struct GridBlock {
  std::string name;
  Origin origin;
  std::vector<Axis> axes;
  bool valid = true;  ///< false: it had errors (or is too large), and is not expanded
  const Axis* axis(const std::string& name_of_axis) const;
};

/// One condition of an override's where = {..}: an axis against values or a range, or the
/// names of grid blocks.
struct Condition {
  std::string key;  ///< an axis or "grid"
  Origin origin;
  std::vector<schema::ParameterValue> values;  ///< any of
  std::optional<double> minimum, maximum;
  std::vector<std::string> grids;
};

struct Override {
  std::size_t index = 0;  ///< 1-based
  Origin origin;
  Origin where_origin;
  std::vector<Condition> where;
  Settings set;
  bool valid = true;
  std::size_t matched = 0;  ///< grid points it applied to (counted by expand_grid)
};

/// The axis values of one grid point, as conditions see them (before any override).
struct Point {
  double nu = 0, mu = 0, gamma_dot = 0, tau = 0, tau_scaled = 0;
  schema::TorqueForm form = schema::TorqueForm::tau;
  /// Every other axis key: the block's axis value, else [scene]'s, else the registry's default
  /// (absent when there is none, e.g. a velocity noise that follows γ̇).
  std::map<std::string, schema::ParameterValue, std::less<>> values;
  /// The block's axes beyond ν, μ, γ̇ and the torque, in the order of the expansion.
  std::vector<std::string> other_axes;
  /// The value of an axis key; monostate when the point has none.
  schema::ParameterValue value(const std::string& key) const;
  /// "nu = 0.3, mu = 0.5, gamma_dot = 0.01, tau = 0" and the block's other axes
  /// (", restitution = 0.9").
  std::string describe() const;
};

/// True when the grid point `p` of block `grid` meets the condition (values compare to 1e-9
/// relative, so a range's 0.30000000000000004 is the list's 0.3).
bool matches(const Condition& c, const Point& p, const std::string& grid);

/// One grid point with everything that applies to it.
struct GridPoint {
  const GridBlock* block = nullptr;
  Point point;
  Settings settings;                   ///< [scene], the point's axes, the overrides in order
  std::vector<std::size_t> overrides;  ///< 1-based indices of the overrides applied
  std::uint64_t replicas = 1;          ///< the campaign's, or the last override's
};

/// Runs (grid points × the most replicas any override asks for) of a block, as a double: the
/// size of a plan before it is made.
double grid_runs(const GridBlock& block, std::uint64_t replicas,
                 const std::vector<Override>& overrides);

/// Every point of every valid block: each axis from the block, else [scene]'s value, else the
/// registry's default, combined in the order ν, μ, γ̇, τ̃, then the block's other axes in the
/// registry's order (not the file's), with the valid
/// overrides that match merged in file order. Counts each override's matches. `scene_line` is
/// the line of [scene], the origin of defaults.
void expand_grid(const std::vector<GridBlock>& blocks, const Settings& scene,
                 std::uint32_t scene_line, std::vector<Override>& overrides, std::uint64_t replicas,
                 const std::function<void(const GridPoint&)>& visit);

}  // namespace spinshear::runner::campaign_file
