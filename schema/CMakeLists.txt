# The schema's rooms (docs/architecture.md): the interchange files, the parameter registry, and
# the store itself (this folder's own library below).
add_subdirectory(interchange)
add_subdirectory(parameters)

# spinshear_schema: the store. The SQL files in sql/ are the schema and its migrations; they are
# embedded into the library at build time, so the library carries them and the files stay plain
# SQL that users can read.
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
  src/store.cpp
  src/statement.cpp
  src/run_store.cpp
  src/stored_runs.cpp
  src/run_status.cpp
  src/collision_rows.cpp
  src/collision_sums.cpp
  src/columns.cpp
  src/collision_columns.cpp
  src/record_queue.cpp
  src/merge.cpp
  src/snapshot_store.cpp
  src/output_file.cpp
  src/compact_store.cpp
  ${embedded_sql}
)
target_include_directories(spinshear_schema
  PUBLIC include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(spinshear_schema PUBLIC spinshear_engine spinshear_interchange PRIVATE SQLite::SQLite3 fmt::fmt spinshear_version
  spinshear_warnings)
