# GoogleTest suite of the analysis library (theory, reference curves, fits, g(r), β_eff) and of
# its read side: collision statistics by SQL, figure tables, and the `spinshear tables` and
# `spinshear fit` commands on small real stores (subprocesses of the built binary).
find_package(GSL REQUIRED)  # the tests integrate densities with GSL's QAGS
find_package(nlohmann_json REQUIRED)

add_executable(analysis_tests
  theory_test.cpp
  kanatani_test.cpp
  reference_curves_test.cpp
  fits_test.cpp
  pair_distribution_test.cpp
  block_average_test.cpp
  effective_roughness_test.cpp
  collision_statistics_test.cpp
  figures_test.cpp
  tables_cli_test.cpp
  structure_test.cpp
  restitution_test.cpp
)
target_link_libraries(analysis_tests PRIVATE spinshear_analysis spinshear_runner spinshear_test_support spinshear_schema spinshear_engine spinshear_version GSL::gsl
  nlohmann_json::nlohmann_json GTest::gtest_main spinshear_warnings)
target_compile_definitions(analysis_tests PRIVATE
  SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>"
  SPINSHEAR_ANALYSIS_DOC="${PROJECT_SOURCE_DIR}/docs/analysis.md"
  SPINSHEAR_PYTHON_DOC="${PROJECT_SOURCE_DIR}/docs/python.md"
  SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns")
add_dependencies(analysis_tests spinshear)
gtest_discover_tests(analysis_tests TEST_PREFIX "analysis." DISCOVERY_TIMEOUT 60)
