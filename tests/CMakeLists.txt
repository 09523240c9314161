# The suites by room (docs/architecture.md), each named <room>_tests with its tests named
# <room>.<Suite>.<Test>, all on the one support library.
add_subdirectory(support)

# spinshear_test_suite(ROOM SOURCES ... [LINK ...] [DEFINITIONS ...] [RUNS_BINARY]): the suite
# ROOM_tests on the support library and GoogleTest, its tests discovered as ROOM.<Suite>.<Test>;
# RUNS_BINARY gives it the built spinshear (SPINSHEAR_BINARY) and builds that first.
function(spinshear_test_suite room)
  cmake_parse_arguments(PARSE_ARGV 1 SUITE "RUNS_BINARY" "" "SOURCES;LINK;DEFINITIONS")
  add_executable(${room}_tests ${SUITE_SOURCES})
  target_link_libraries(${room}_tests PRIVATE ${SUITE_LINK} spinshear_test_support
    GTest::gtest_main spinshear_warnings)
  target_compile_definitions(${room}_tests PRIVATE ${SUITE_DEFINITIONS})
  if(SUITE_RUNS_BINARY)
    target_compile_definitions(${room}_tests PRIVATE SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>")
    add_dependencies(${room}_tests spinshear)
  endif()
  gtest_discover_tests(${room}_tests TEST_PREFIX "${room}." DISCOVERY_TIMEOUT 60)
endfunction()

foreach(component engine interchange parameters schema runner analysis planning apps package python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
