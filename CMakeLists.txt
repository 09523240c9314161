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

# The Python module (python/, docs/python.md): pybind11 on Debian's /usr/bin/python3, the
# interpreter Debian's python3-numpy and python3-pandas belong to (not a pyenv or conda python3
# earlier on PATH). On by default where pybind11 is found; the test suite needs it.
# pybind11 takes the interpreter found here (FindPython3) when it is found first.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
option(SPINSHEAR_PYTHON "Build the Python module (pybind11)" ${pybind11_FOUND})
if(SPINSHEAR_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "SPINSHEAR_PYTHON is ON but pybind11 or Python3 (${Python3_EXECUTABLE}, "
                        "its headers) was not found: install Debian's "
                        "pybind11-dev python3-pybind11 python3-dev (scripts/setup.sh does) or "
                        "configure with -DSPINSHEAR_PYTHON=OFF -DSPINSHEAR_BUILD_TESTS=OFF")
  endif()
  # The module links the project's static libraries into a shared object, so they are compiled
  # position-independent; without semantic interposition GCC inlines and calls within a library
  # as it does for the executable's default PIE code.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
elseif(SPINSHEAR_BUILD_TESTS)
  message(FATAL_ERROR "the test suite tests the Python module: install Debian's pybind11-dev "
                      "python3-pybind11 python3-dev (scripts/setup.sh does), or configure with "
                      "-DSPINSHEAR_BUILD_TESTS=OFF to build without both")
endif()

add_library(spinshear_warnings INTERFACE)
target_compile_options(spinshear_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${SPINSHEAR_WERROR}>:-Werror>)

include(cmake/version.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# fmt formats the numbers of tables, messages and ids everywhere but in the engine.
find_package(fmt REQUIRED)

# The libraries in data-flow order (architecture.md), then the executable.
foreach(component engine schema runner analysis apps python)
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
