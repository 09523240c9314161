# GoogleTest suite of the store: schema, migrations, writing, resuming, faults, views and the
# SQL cookbook of docs/schema.md; the subprocess tests run the built spinshear binary.
find_package(SQLite3 REQUIRED)

add_executable(schema_tests
  store_test.cpp
  cli_store_test.cpp
  views_test.cpp
  merge_test.cpp
  cookbook_test.cpp
  crash_test.cpp
)
target_link_libraries(schema_tests PRIVATE spinshear_schema spinshear_runner
  spinshear_test_support SQLite::SQLite3 GTest::gtest_main
  fmt::fmt spinshear_warnings)
target_compile_definitions(schema_tests PRIVATE
  SPINSHEAR_BINARY="$<TARGET_FILE:spinshear>"
  SPINSHEAR_SQL_DIR="${PROJECT_SOURCE_DIR}/schema/sql"
  SPINSHEAR_SCHEMA_DOC="${PROJECT_SOURCE_DIR}/docs/schema.md")
add_dependencies(schema_tests spinshear)
gtest_discover_tests(schema_tests TEST_PREFIX "schema." DISCOVERY_TIMEOUT 60)
