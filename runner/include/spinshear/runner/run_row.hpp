#pragma once
// Between a run's specification and its store: the row a run is registered with (its identity
// and the runs table's columns, from the parameter registry), and whether a complete run in a
// store holds the window a specification asks for. The store knows no parameter; the registry
// knows no store; this is where the two meet.
#include <cstdint>
#include <string>

#include "spinshear/schema/run_spec.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/store.hpp"

namespace spinshear::runner {

/// The run's row: run_id and canonical text (and those of identity version 1), N, the realised
/// ν, the torque's form, and every column of the registry with the value stored for `spec`.
schema::RunRow run_row(const schema::RunSpec& spec);

/// Whether a complete run holds the window `spec` asks for: a fixed window at least as long,
/// or a targeted one whose stored summary meets every target (or that reached the cap).
struct WindowVerdict {
  bool satisfied = false;
  bool can_grow = false;             ///< the store keeps the final state a run grows from
  std::uint64_t measured_steps = 0;  ///< the window the store holds
  std::string reason;                ///< "measured 2000 steps, 4000 asked" etc.
};
WindowVerdict window_verdict(schema::Store& store, std::int64_t run, const schema::RunSpec& spec);

}  // namespace spinshear::runner
