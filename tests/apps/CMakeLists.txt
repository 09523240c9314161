find_package(nlohmann_json REQUIRED)
add_executable(cli_tests cli_test.cpp)
target_link_libraries(cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt
  spinshear_warnings)
target_compile_definitions(cli_tests PRIVATE SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>"
  SPINSHEAR_PYTHON_DOC="${PROJECT_SOURCE_DIR}/docs/python.md")
add_dependencies(cli_tests spinshear)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60)
