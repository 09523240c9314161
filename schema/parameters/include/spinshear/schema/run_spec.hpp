#pragma once
// A run's full specification and its identity: a hash of the canonical parameters, so the
// same run is recognised wherever and whenever it is asked for. It lives with the parameter
// registry, which makes the canonical text; the store receives the identity as text
// (runner/run_row.hpp) and refuses a file that belongs to another run (architecture.md).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "spinshear/engine/measurement.hpp"
#include "spinshear/engine/particles.hpp"
#include "spinshear/engine/protocol.hpp"
#include "spinshear/engine/scene.hpp"
#include "spinshear/schema/window_target.hpp"

namespace spinshear::schema {

/// What a run writes beyond its summary. Each one is an effect: off costs nothing.
struct Recording {
  bool collisions = false;        ///< every collision of the window (physics.md §7)
  bool samples = false;           ///< the observables' time series
  bool pair_distribution = true;  ///< g(r) histogram (needed for g0)
  /// Collision rows in double precision (record.collision_precision = "double"); by default
  /// float32 precision, half the size (docs/schema.md, `collisions`).
  bool collisions_in_double = false;
  /// Each collision's friction and dashpot work (record.collision_books, physics.md §12); without
  /// them (the default) friction_work and normal_work are NULL and the engine skips what they
  /// cost: about half of what recording every collision costs (docs/schema.md, collisions).
  bool collision_books = false;
};

/// A state to start from instead of placed disks (a packing made elsewhere): see
/// schema/initial_state.hpp. Its hash is part of the run's identity, its file name is not.
struct InitialState {
  std::string file;             ///< as given
  std::string hash;             ///< 16 hex digits of a hash of the file's bytes
  double box = 0;               ///< L [a]
  engine::Particles particles;  ///< x, y in [0, L)
  bool has_velocities = false;  ///< else the scene's initial velocities are assigned
};

/// An error-targeted window: from protocol.measure_steps (the minimum) in chunks until every
/// target is met or max_measure_steps is measured (schema/window_target.hpp). Like the window's
/// length, not part of the identity.
struct WindowTarget {
  TargetErrors relative_error;          ///< empty: a fixed window of protocol.measure_steps
  std::uint64_t max_measure_steps = 0;  ///< the cap (>= measure_steps) when targeted
  bool active() const { return !relative_error.empty(); }
};

/// A warm-up chosen by the drift test (warmup_strain = "auto", physics.md §13): the first window
/// starts after protocol.warmup_steps; whenever σ_+, p or T_t drift in a window, that window
/// becomes warm-up and a new one starts, until the three pass or the warm-up would pass the cap.
/// The window is the chunk, so an auto run's identity holds the window's length.
struct AutoWarmup {
  bool active = false;
  std::uint64_t max_warmup_steps = 0;  ///< the cap of the warm-up
};

/// How the torque was given: τ̃ itself or τ̃/γ̇² (physics.md §4). Both are stored.
enum class TorqueForm { tau, tau_scaled };

struct RunSpec {
  engine::Scene scene;  ///< scene.tau is always τ̃ itself
  TorqueForm torque_form = TorqueForm::tau;
  std::uint64_t replica = 0;
  engine::RunProtocol protocol;
  Recording record;
  /// g(r) binning, g0 fit width and profile bins: they change g0 and the profiles, so they are
  /// part of the identity (the g(r) ones only when g(r) is recorded).
  engine::MeasurementOptions measurement;
  /// How the engine computes, not what: never part of the identity (threads give identical
  /// results).
  engine::NumericalOptions numerical;
  /// Steps between frames of the snapshots table (0: only the final state of a complete run,
  /// which is always kept). In the identity only when set, so other runs keep their ids.
  std::uint64_t snapshot_every = 0;
  /// Start from this state (its box and N set scene.box and scene.nu); null: placed disks.
  /// In the identity only when set, so other runs keep their ids.
  std::shared_ptr<const InitialState> initial;
  /// The window's target and cap (none: the window is protocol.measure_steps).
  WindowTarget target;
  /// warmup_strain = "auto": protocol.warmup_steps is the first window's warm-up.
  AutoWarmup auto_warmup;

  /// τ̃/γ̇² (NaN when γ̇ = 0).
  double tau_scaled() const;
  /// One "key=value" line per parameter, sorted, doubles with 17 significant digits: the
  /// run's identity, its physics (scene, seed, replica, warm-up, sampling, what is recorded).
  /// The window's length (measure_steps, target, cap) is not in it: a longer window is the same
  /// run grown (identity version 2, docs/schema.md).
  std::string canonical() const;
  /// 16 hex digits of a 64-bit FNV-1a hash of canonical().
  std::string id() const;
  /// The canonical text of identity version 1 (spinshear before the window left the identity):
  /// canonical() plus the line measure_steps=N. Stores made then hold it; they are matched by it.
  std::string legacy_canonical() const;
  /// The id those stores have: the hash of legacy_canonical().
  std::string legacy_id() const;
  /// This run with its collisions' energy books, when it records collisions without them: the
  /// run a spinshear made at the same settings while the books were on by default, whose store
  /// serves this run (it holds everything this run would, and the books besides).
  std::optional<RunSpec> booked() const;
};

/// 16 hex digits of a 64-bit FNV-1a hash of a canonical text.
std::string identity_hash(const std::string& canonical);

/// Throws engine::SceneError naming the parameter and its allowed range.
void validate(const RunSpec& spec);

}  // namespace spinshear::schema
