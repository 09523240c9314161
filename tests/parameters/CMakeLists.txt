# GoogleTest suite of the parameter registry (schema/parameters): everything that must agree with
# it (the canonical text of stored runs, the runs table, the options of `simulate`, the campaign
# keys and docs/campaigns.md), run identities, memory budgets, and a fuzzer over every parameter.
# Campaign files are read with the runner, which is how users give parameters.
find_package(nlohmann_json REQUIRED)

add_executable(parameters_tests
  parameters_test.cpp
  identity_test.cpp
  memory_test.cpp
  fuzz_test.cpp
)
target_link_libraries(parameters_tests PRIVATE spinshear_runner spinshear_parameters
  spinshear_test_support GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt
  spinshear_warnings)
target_compile_definitions(parameters_tests PRIVATE
  SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns"
  SPINSHEAR_CAMPAIGNS_DOC="${PROJECT_SOURCE_DIR}/docs/campaigns.md"
  SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>")
add_dependencies(parameters_tests spinshear)
gtest_discover_tests(parameters_tests TEST_PREFIX "parameters." DISCOVERY_TIMEOUT 60)
