# GoogleTest suite of the parameter registry (schema/parameters): everything that must agree with
# it (the canonical text of stored runs, the runs table, the options of `simulate`, the campaign
# keys and docs/campaigns.md), run identities, memory budgets, and a fuzzer over every parameter.
# Campaign files are read with the runner, which is how users give parameters.
find_package(nlohmann_json REQUIRED)

spinshear_test_suite(parameters RUNS_BINARY
  SOURCES
    parameters_test.cpp
    identity_test.cpp
    memory_test.cpp
    fuzz_test.cpp
  LINK spinshear_runner spinshear_parameters nlohmann_json::nlohmann_json fmt::fmt
  DEFINITIONS
    SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns"
    SPINSHEAR_CAMPAIGNS_DOC="${PROJECT_SOURCE_DIR}/docs/campaigns.md")
