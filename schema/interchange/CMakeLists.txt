# spinshear_interchange: the files other programs read and write (docs/architecture.md): LAMMPS
# data and dump files, extended XYZ, LAMMPS data files read back as a run's initial state, and
# the LAMMPS input that runs a scene's laws.
# Only engine types go in and out; no SQLite.
add_library(spinshear_interchange
  src/lammps_files.cpp
  src/lammps_input.cpp
  src/frame.cpp
)
target_include_directories(spinshear_interchange PUBLIC include)
target_link_libraries(spinshear_interchange PUBLIC spinshear_engine fmt::fmt PRIVATE spinshear_warnings)
