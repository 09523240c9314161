add_executable(engine_bench engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE spinshear_engine benchmark::benchmark spinshear_warnings)

add_executable(compare_lammps compare_lammps.cpp)
target_link_libraries(compare_lammps PRIVATE spinshear_engine fmt::fmt spinshear_warnings)

# The cost of recording every collision into the store (issue 3).
add_executable(store_bench store_bench.cpp)
target_link_libraries(store_bench PRIVATE spinshear_runner spinshear_schema spinshear_engine spinshear_warnings)

# The hot loop alone between callgrind's instrumentation marks (docs/engine.md, profiles).
add_executable(kernel_profile kernel_profile.cpp)
target_link_libraries(kernel_profile PRIVATE spinshear_engine spinshear_warnings)

# The long comparison of a sheared spring state with LAMMPS gran/hooke/history (docs/engine.md).
add_executable(lammps_stress lammps_stress.cpp)
target_link_libraries(lammps_stress PRIVATE spinshear_interchange spinshear_engine fmt::fmt
  spinshear_warnings)

# The speed table of the contact laws and sizes beside LAMMPS serial (docs/engine.md).
add_executable(law_rates law_rates.cpp)
target_link_libraries(law_rates PRIVATE spinshear_interchange spinshear_engine fmt::fmt
  spinshear_warnings)

# What a run's completion spends on its collision aggregates, on a copy of a real store
# (docs/schema.md, what reads cost).
add_executable(completion_cost completion_cost.cpp)
target_link_libraries(completion_cost PRIVATE spinshear_schema spinshear_engine spinshear_warnings)
