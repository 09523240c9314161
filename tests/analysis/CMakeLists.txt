# GoogleTest suite of the analysis library (theory, reference curves, fits, g(r), β_eff).
find_package(GSL REQUIRED)  # the tests integrate densities with GSL's QAGS

add_executable(analysis_tests
  theory_test.cpp
  kanatani_test.cpp
  reference_curves_test.cpp
  fits_test.cpp
  pair_distribution_test.cpp
  block_average_test.cpp
  effective_roughness_test.cpp
)
target_link_libraries(analysis_tests PRIVATE spinshear_analysis spinshear_engine GSL::gsl GTest::gtest_main
  spinshear_warnings)
gtest_discover_tests(analysis_tests)
