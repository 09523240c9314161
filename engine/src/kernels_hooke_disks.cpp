// The kernels of one normal law and one size policy (kernels.hpp).
#include "kernels.hpp"

namespace spinshear::engine {
template void Simulation::install_kernels_of<laws::Hooke, effects::DiskSizes>();
}  // namespace spinshear::engine
