# spinshear_planning: what a campaign will cost and what accuracy buys (docs/architecture.md,
# docs/accuracy.md): the cost model calibrated on this machine, the disk estimate, the
# accuracy-versus-cost report of an accuracy campaign, the accuracy model fitted to it, and the
# proposals of `spinshear plan --tolerance`. It reads campaign files and runs short calibrations
# through the runner, and reads accuracy campaigns' stores through the analysis library.
find_package(tomlplusplus REQUIRED)

add_library(spinshear_planning
  src/cost.cpp
  src/disk_estimate.cpp
  src/collision_rates.cpp
  src/cost_report.cpp
  src/cost_report_output.cpp
  src/accuracy_model.cpp
  src/tolerance_plan.cpp
)
target_include_directories(spinshear_planning PUBLIC include)
target_link_libraries(spinshear_planning
  PUBLIC spinshear_runner spinshear_analysis
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus spinshear_version spinshear_warnings)
