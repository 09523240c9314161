# GoogleTest suite of the interchange with other programs: LAMMPS data and dump files,
# extended XYZ, the snapshots table, `spinshear export`, and the checks against the real LAMMPS
# (`lmp`, installed by scripts/setup.sh; the suite fails, never skips, without it).
find_package(SQLite3 REQUIRED)
find_program(SPINSHEAR_LMP lmp REQUIRED)

add_executable(interchange_tests
  lammps_files_test.cpp
  snapshots_test.cpp
  export_cli_test.cpp
  lammps_check_test.cpp
  lammps_laws_test.cpp
  options_test.cpp
  import_test.cpp
)
target_link_libraries(interchange_tests PRIVATE spinshear_schema spinshear_runner
  spinshear_test_support SQLite::SQLite3 GTest::gtest_main
  fmt::fmt spinshear_warnings)
target_compile_definitions(interchange_tests PRIVATE
  SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>"
  SPINSHEAR_LMP="${SPINSHEAR_LMP}")
add_dependencies(interchange_tests spinshear)
gtest_discover_tests(interchange_tests TEST_PREFIX "interchange." DISCOVERY_TIMEOUT 60)
