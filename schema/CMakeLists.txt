add_library(spinshear_schema
  src/run_spec.cpp
)
target_include_directories(spinshear_schema PUBLIC include)
target_link_libraries(spinshear_schema PUBLIC spinshear_engine PRIVATE spinshear_warnings)
