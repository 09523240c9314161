find_package(tomlplusplus REQUIRED)

add_library(spinshear_runner
  src/campaign.cpp
  src/campaign_reader.cpp
  src/campaign_blocks.cpp
  src/campaign_grid.cpp
  src/campaign_settings.cpp
  src/diagnostics.cpp
  src/campaign_dir.cpp
  src/run_lock.cpp
  src/run_state.cpp
  src/subprocess.cpp
  src/run_one.cpp
  src/start_simulation.cpp
  src/snapshot_recorder.cpp
  src/run_row.cpp
  src/execute_run.cpp
  src/local_backend.cpp
  src/slurm_backend.cpp
  src/merge_runs.cpp
  src/campaign_status.cpp
)
target_include_directories(spinshear_runner PUBLIC include)
target_link_libraries(spinshear_runner PUBLIC spinshear_schema spinshear_parameters spinshear_interchange PRIVATE tomlplusplus::tomlplusplus
  fmt::fmt spinshear_warnings)
