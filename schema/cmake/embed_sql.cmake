# Embeds schema/sql/*.sql (the migrations NNNN_name.sql and the other scripts) into a C++ header as raw string literals, in file-name order,
# so the library carries its schema and migrations and the .sql files stay plain SQL.
# Usage: cmake -DSQL_DIR=<dir> -DOUTPUT=<header> -P embed_sql.cmake
file(GLOB sql_files "${SQL_DIR}/*.sql")
list(SORT sql_files)
set(delimiter "spinshear_sql")
set(body "")
foreach(file IN LISTS sql_files)
  get_filename_component(name "${file}" NAME)
  file(READ "${file}" text)
  string(FIND "${text}" ")${delimiter}\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${file} contains the raw-string delimiter )${delimiter}\"")
  endif()
  string(APPEND body "    {\"${name}\", R\"${delimiter}(${text})${delimiter}\"},\n")
endforeach()
set(content "// Generated from schema/sql/*.sql by schema/cmake/embed_sql.cmake: do not edit.
#pragma once
#include <string_view>

namespace spinshear::schema::embedded {

struct SqlFile {
  std::string_view name;
  std::string_view text;
};

inline constexpr SqlFile kSqlFiles[] = {
${body}};

}  // namespace spinshear::schema::embedded
")
# Rewrite only on change, so an unchanged schema rebuilds nothing.
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
  if(old STREQUAL content)
    return()
  endif()
endif()
file(WRITE "${OUTPUT}" "${content}")
