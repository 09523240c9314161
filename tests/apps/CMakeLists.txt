# GoogleTest suite of the executable: what a user types and sees (subprocesses of spinshear).
find_package(nlohmann_json REQUIRED)
spinshear_test_suite(apps RUNS_BINARY
  SOURCES
    cli_test.cpp
    output_files_test.cpp
    usage_errors_test.cpp
  LINK nlohmann_json::nlohmann_json fmt::fmt
  DEFINITIONS
    SPINSHEAR_PYTHON_DOC="${PROJECT_SOURCE_DIR}/docs/python.md"
    SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns")
