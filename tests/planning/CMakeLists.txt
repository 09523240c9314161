# GoogleTest suite of the planning room (analysis/planning): the cost model and its calibration,
# the accuracy-versus-cost report on a small real campaign, the accuracy model, the proposals of
# plan --tolerance as a library, and `spinshear plan` end to end.
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)

add_executable(planning_tests
  cost_test.cpp
  cost_report_test.cpp
  accuracy_model_test.cpp
  tolerance_plan_test.cpp
  plan_command_test.cpp
)
target_link_libraries(planning_tests PRIVATE spinshear_planning spinshear_test_support
  SQLite::SQLite3 GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt spinshear_warnings)
target_compile_definitions(planning_tests PRIVATE
  SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>"
  SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns")
add_dependencies(planning_tests spinshear)
gtest_discover_tests(planning_tests TEST_PREFIX "planning." DISCOVERY_TIMEOUT 60)
