# spinshear_parameters: the parameter registry (docs/architecture.md). Every run parameter once:
# its option, campaign key, default, range and help; the run's specification and identity (the
# canonical text and its hash); validation, memory budgets, error-targeted windows and "did you
# mean". It reads an initial state through the interchange files; it knows no SQLite.
add_library(spinshear_parameters
  src/run_spec.cpp
  src/parameters.cpp
  src/recording_parameters.cpp
  src/parameter_values.cpp
  src/resolve.cpp
  src/memory_budget.cpp
  src/window_target.cpp
  src/nearest_name.cpp
  src/initial_state.cpp
)
target_include_directories(spinshear_parameters PUBLIC include)
target_link_libraries(spinshear_parameters PUBLIC spinshear_engine spinshear_interchange
  PRIVATE fmt::fmt spinshear_warnings)
