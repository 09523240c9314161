find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_executable(spinshear
  spinshear/main.cpp
  spinshear/simulate_command.cpp
  spinshear/plan_command.cpp
  spinshear/run_command.cpp
  spinshear/run_one_command.cpp
  spinshear/status_command.cpp
  spinshear/merge_command.cpp
  spinshear/tables_command.cpp
  spinshear/fit_command.cpp
  spinshear/report_command.cpp
  spinshear/export_command.cpp
  spinshear/summary_output.cpp
)
target_link_libraries(spinshear PRIVATE spinshear_engine spinshear_schema spinshear_runner spinshear_analysis CLI11::CLI11 nlohmann_json::nlohmann_json
  spinshear_warnings)
set_target_properties(spinshear PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
