# GoogleTest suite of the planning room (analysis/planning): the cost model and its calibration,
# the accuracy-versus-cost report on a small real campaign, the accuracy model, the proposals of
# plan --tolerance as a library, and `spinshear plan` end to end.
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)

spinshear_test_suite(planning RUNS_BINARY
  SOURCES
    cost_test.cpp
    disk_estimate_test.cpp
    cost_report_test.cpp
    accuracy_model_test.cpp
    tolerance_plan_test.cpp
    plan_command_test.cpp
  LINK spinshear_planning SQLite::SQLite3 nlohmann_json::nlohmann_json fmt::fmt
  DEFINITIONS
    SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns")
