# spinshear_test_support: the one support library of the suites (docs/architecture.md, tests):
# temporary folders, the process runner, stores, campaigns, CSV files and the engine's brute-force
# references. Header-only; a suite includes "support/<name>.hpp" and links what those headers use.
add_library(spinshear_test_support INTERFACE)
target_include_directories(spinshear_test_support INTERFACE ${PROJECT_SOURCE_DIR}/tests)
