#pragma once
// The memory a run needs: memory_budget.hpp's estimate for its scene, with the g(r) bins the
// engine allocates (up to L/3). What the parameters check against --max-memory and what the
// Slurm scripts ask for (--mem).
#include "spinshear/schema/memory_budget.hpp"
#include "spinshear/schema/run_spec.hpp"

namespace spinshear::schema {

MemoryEstimate estimate_memory(const RunSpec& spec);

}  // namespace spinshear::schema
