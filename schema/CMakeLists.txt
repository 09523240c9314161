# spinshear_schema: the data contract. The SQL files in sql/ are the schema and its migrations;
# they are embedded into the library at build time, so the library carries them and the files
# stay plain SQL that users can read.
find_package(SQLite3 REQUIRED)

file(GLOB SPINSHEAR_SQL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sql/*.sql)
set(embedded_sql ${CMAKE_CURRENT_BINARY_DIR}/generated/spinshear/schema/embedded_sql.hpp)
add_custom_command(
  OUTPUT ${embedded_sql}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/sql -DOUTPUT=${embedded_sql}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_sql.cmake
  DEPENDS ${SPINSHEAR_SQL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_sql.cmake
  COMMENT "Embedding schema/sql/*.sql"
  VERBATIM)

add_library(spinshear_schema
  src/run_spec.cpp
  src/parameters.cpp
  src/store.cpp
  src/run_store.cpp
  src/merge.cpp
  src/lammps_files.cpp
  src/snapshot_store.cpp
  src/initial_state.cpp
  src/window_target.cpp
  src/nearest_name.cpp
  ${embedded_sql}
)
target_include_directories(spinshear_schema
  PUBLIC include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(spinshear_schema PUBLIC spinshear_engine PRIVATE SQLite::SQLite3 fmt::fmt spinshear_version
  spinshear_warnings)
