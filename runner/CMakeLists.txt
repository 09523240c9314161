add_library(spinshear_runner
  src/run_spec.cpp
)
target_include_directories(spinshear_runner PUBLIC include)
target_link_libraries(spinshear_runner PUBLIC spinshear_engine PRIVATE spinshear_warnings)
