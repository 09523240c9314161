# GoogleTest suite of the interchange with other programs: LAMMPS data and dump files,
# extended XYZ and the snapshots table.
find_package(SQLite3 REQUIRED)

add_executable(interchange_tests
  lammps_files_test.cpp
  snapshots_test.cpp
)
target_link_libraries(interchange_tests PRIVATE spinshear_schema SQLite::SQLite3 GTest::gtest_main
  spinshear_warnings)
target_compile_definitions(interchange_tests PRIVATE
  SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>")
add_dependencies(interchange_tests spinshear)
gtest_discover_tests(interchange_tests DISCOVERY_TIMEOUT 60)
