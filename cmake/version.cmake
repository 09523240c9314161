# The code version a result cites (`spinshear --version`, runs.code_version, every CSV header):
# the project version of project(VERSION) plus the git commit of the tree at build time.
# Only the small library spinshear_version depends on git: its one source is regenerated at
# every build (cmake/write_version.cmake) and rewritten only when HEAD or the dirty state
# changed, so a new commit recompiles one file and relinks, never a full rebuild.
set(version_dir ${PROJECT_BINARY_DIR}/generated/version)
file(CONFIGURE OUTPUT ${version_dir}/spinshear/version.hpp CONTENT [[
// Generated from cmake/version.cmake; do not edit.
#pragma once

namespace spinshear {

/// The project version of CMake's project(VERSION), e.g. "0.1.0".
inline constexpr const char* project_version = "@PROJECT_VERSION@";

/// "<project version>+g<commit>[-dirty]" of the tree this binary was built from
/// ("+nogit" outside a git checkout): stored in runs.code_version and every CSV header.
const char* code_version() noexcept;

}  // namespace spinshear
]] @ONLY)

set(version_source ${version_dir}/version.cpp)
add_custom_target(spinshear_version_source
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DOUTPUT=${version_source} -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${version_source}
  COMMENT "Code version from git"
  VERBATIM)
add_library(spinshear_version STATIC ${version_source})
add_dependencies(spinshear_version spinshear_version_source)
target_include_directories(spinshear_version PUBLIC ${version_dir})
target_link_libraries(spinshear_version PRIVATE spinshear_warnings)
