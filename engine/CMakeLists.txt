add_library(spinshear_engine
  src/scene.cpp
  src/statistics.cpp
  src/initial_state.cpp
  src/neighbour_list.cpp
  src/simulation.cpp
  src/collision_tracker.cpp
  src/measurement.cpp
  src/contact_value.cpp
  src/bond_order.cpp
  src/bond_pairs.cpp
  src/protocol.cpp
  src/checkpoint.cpp
  src/checkpoint_state.cpp
  src/checkpoint_legacy.cpp
  src/thread_team.cpp
  src/size_distribution.cpp
  src/sized_placement.cpp
  src/relaxation.cpp
  src/contact_history.cpp
  src/hertz.cpp
  # The step's kernels, one file per normal law and size policy (src/kernels.hpp).
  src/kernels_hooke_seed.cpp
  src/kernels_hooke_disks.cpp
  src/kernels_damped_hooke_seed.cpp
  src/kernels_damped_hooke_disks.cpp
  src/kernels_hertz_seed.cpp
  src/kernels_hertz_disks.cpp
)
target_include_directories(spinshear_engine PUBLIC include)
target_link_libraries(spinshear_engine PUBLIC Eigen3::Eigen PRIVATE spinshear_warnings)
# Threads inside a run (NumericalOptions::threads) are a std::thread team (src/thread_team.hpp);
# OpenMP is used only for its `omp simd` reductions, which need no runtime.
find_package(Threads REQUIRED)
target_link_libraries(spinshear_engine PUBLIC Threads::Threads)
target_compile_options(spinshear_engine PRIVATE -fopenmp-simd)
# No fused multiply-add anywhere: the AVX2 and AVX-512 paths of the particle loops must round
# every operation as the x86-64-v2 baseline does (which has no FMA), bit for bit.
target_compile_options(spinshear_engine PRIVATE -ffp-contract=off)
# The loops of the samples' ψ6 choose without branches, so that they are vectorised: the
# compiler may evaluate both sides of a choice only if no floating-point operation traps (the
# engine never enables traps), and a square root is one instruction only if it need not set
# errno (its arguments are never negative). Neither changes a result.
set_source_files_properties(src/bond_order.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-trapping-math;-fno-math-errno")
