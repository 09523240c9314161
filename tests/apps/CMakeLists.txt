# GoogleTest suite of the executable: what a user types and sees (subprocesses of spinshear).
find_package(nlohmann_json REQUIRED)
add_executable(apps_tests cli_test.cpp output_files_test.cpp usage_errors_test.cpp)
target_link_libraries(apps_tests PRIVATE spinshear_test_support GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt
  spinshear_warnings)
target_compile_definitions(apps_tests PRIVATE SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>"
  SPINSHEAR_PYTHON_DOC="${PROJECT_SOURCE_DIR}/docs/python.md"
  SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns")
add_dependencies(apps_tests spinshear)
gtest_discover_tests(apps_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)
