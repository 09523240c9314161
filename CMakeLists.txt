cmake_minimum_required(VERSION 3.25)
project(spinshear VERSION 0.1.0 LANGUAGES CXX)

include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SPINSHEAR_WERROR "Treat warnings as errors" OFF)
option(SPINSHEAR_BUILD_TESTS "Build the test suites" ON)
option(SPINSHEAR_BUILD_BENCH "Build the benchmarks" ON)

add_library(spinshear_warnings INTERFACE)
target_compile_options(spinshear_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${SPINSHEAR_WERROR}>:-Werror>)

include(cmake/version.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# fmt formats the numbers of tables, messages and ids everywhere but in the engine.
find_package(fmt REQUIRED)

# The libraries in data-flow order (architecture.md), then the executable.
foreach(component engine schema runner analysis apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()

include(cmake/install.cmake)
include(cmake/package.cmake)

if(SPINSHEAR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(SPINSHEAR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
