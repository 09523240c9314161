# GoogleTest suite of the interchange with other programs: LAMMPS data and dump files,
# extended XYZ, the snapshots table, `spinshear export`, and the checks against the real LAMMPS
# (`lmp`, installed by scripts/setup.sh; the suite fails, never skips, without it).
find_package(SQLite3 REQUIRED)
find_program(SPINSHEAR_LMP lmp REQUIRED)

spinshear_test_suite(interchange RUNS_BINARY
  SOURCES
    lammps_files_test.cpp
    snapshots_test.cpp
    export_cli_test.cpp
    lammps_check_test.cpp
    options_test.cpp
    import_test.cpp
  LINK spinshear_schema spinshear_runner SQLite::SQLite3 fmt::fmt
  DEFINITIONS
    SPINSHEAR_LMP="${SPINSHEAR_LMP}")
