find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# The summary of a run as simulate prints it (table and --json): the executable's, and the result
# object of the Python module's simulate (python/).
add_library(spinshear_apps_output STATIC spinshear/summary_output.cpp)
target_include_directories(spinshear_apps_output PUBLIC spinshear)
target_link_libraries(spinshear_apps_output PUBLIC spinshear_engine spinshear_parameters
  spinshear_runner nlohmann_json::nlohmann_json PRIVATE fmt::fmt spinshear_warnings)

add_executable(spinshear
  spinshear/main.cpp
  spinshear/simulate_command.cpp
  spinshear/plan_command.cpp
  spinshear/plan_disk.cpp
  spinshear/plan_tolerance_output.cpp
  spinshear/run_command.cpp
  spinshear/run_one_command.cpp
  spinshear/status_command.cpp
  spinshear/merge_command.cpp
  spinshear/tables_command.cpp
  spinshear/fit_command.cpp
  spinshear/report_command.cpp
  spinshear/export_command.cpp
  spinshear/option_checks.cpp
  spinshear/store_arguments.cpp
)
target_link_libraries(spinshear PRIVATE spinshear_apps_output spinshear_engine spinshear_schema spinshear_runner spinshear_analysis spinshear_planning spinshear_version CLI11::CLI11 nlohmann_json::nlohmann_json
  fmt::fmt spinshear_warnings)
set_target_properties(spinshear PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS spinshear RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `spinshear help TOPIC`: excerpts of the docs embedded at build time (cmake/help_topics.cmake).
set(help_topics_source ${CMAKE_CURRENT_BINARY_DIR}/generated/help_topics.cpp)
add_custom_command(
  OUTPUT ${help_topics_source}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${help_topics_source}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_help.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/cmake/embed_help.cmake ${PROJECT_SOURCE_DIR}/cmake/help_topics.cmake
          ${PROJECT_SOURCE_DIR}/docs/campaigns.md ${PROJECT_SOURCE_DIR}/docs/schema.md
          ${PROJECT_SOURCE_DIR}/docs/analysis.md
  COMMENT "Embedding the help topics from docs/"
  VERBATIM)
target_sources(spinshear PRIVATE spinshear/help_command.cpp ${help_topics_source})
target_include_directories(spinshear PRIVATE spinshear)

# The man pages, made by help2man from the --help texts of the built program (all targets), and
# installed into share/man/man1.
option(SPINSHEAR_MAN_PAGES "Generate the man pages with help2man" ON)
if(SPINSHEAR_MAN_PAGES)
  find_program(HELP2MAN help2man)
  if(NOT HELP2MAN)
    message(FATAL_ERROR "help2man not found: install Debian's help2man (scripts/setup.sh does) "
                        "or configure with -DSPINSHEAR_MAN_PAGES=OFF")
  endif()
  set(man_dir ${CMAKE_CURRENT_BINARY_DIR}/man)
  add_custom_command(
    OUTPUT ${man_dir}/spinshear.1.gz
    COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:spinshear> -DHELP2MAN=${HELP2MAN}
            -DOUTPUT_DIR=${man_dir} -P ${PROJECT_SOURCE_DIR}/cmake/man_pages.cmake
    DEPENDS spinshear ${PROJECT_SOURCE_DIR}/cmake/man_pages.cmake
    COMMENT "Man pages from spinshear --help (help2man)"
    VERBATIM)
  add_custom_target(spinshear_man_pages ALL DEPENDS ${man_dir}/spinshear.1.gz)
  install(DIRECTORY ${man_dir}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
