# GoogleTest suite of the runner: campaign files and their errors, grid expansion, execute_run,
# growing windows, the campaign folder, and run, run-one, status and merge end to end.
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)
spinshear_test_suite(runner RUNS_BINARY
  SOURCES
    campaign_test.cpp
    validation_test.cpp
    shipped_campaigns_test.cpp
    campaign_dir_test.cpp
    run_command_test.cpp
    status_merge_test.cpp
    grid_test.cpp
    execute_run_test.cpp
    compact_store_test.cpp
    auto_warmup_test.cpp
    grow_test.cpp
    grow_campaign_test.cpp
    slurm_scripts_test.cpp
    merge_determinism_test.cpp
    checkpoint_check_test.cpp
    campaign_files_test.cpp
  LINK spinshear_runner SQLite::SQLite3 nlohmann_json::nlohmann_json fmt::fmt
  DEFINITIONS
    SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns"
    SPINSHEAR_CAMPAIGNS_DOC="${PROJECT_SOURCE_DIR}/docs/campaigns.md"
    SPINSHEAR_CAMPAIGN_IDS="${CMAKE_CURRENT_SOURCE_DIR}/shipped_campaign_ids.txt")

# The Slurm backend against a real one-node Slurm started by scripts/slurm-local.sh (as root).
add_test(NAME runner.slurm.RealClusterRunsTheArrayAndMerges
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_backend_test.sh $<TARGET_FILE:spinshear>
          ${PROJECT_SOURCE_DIR})
set_tests_properties(runner.slurm.RealClusterRunsTheArrayAndMerges PROPERTIES
  TIMEOUT 300 RESOURCE_LOCK slurm_ports)
