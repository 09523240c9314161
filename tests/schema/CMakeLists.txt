# GoogleTest suite of the store: schema, migrations, writing, resuming, faults, views and the
# SQL cookbook of docs/schema.md; the subprocess tests run the built spinshear binary.
find_package(SQLite3 REQUIRED)

spinshear_test_suite(schema RUNS_BINARY
  SOURCES
    store_test.cpp
    cli_store_test.cpp
    views_test.cpp
    merge_test.cpp
    cookbook_test.cpp
    crash_test.cpp
    columns_test.cpp
    packed_rows_test.cpp
    derived_samples_test.cpp
  LINK spinshear_schema spinshear_runner SQLite::SQLite3 fmt::fmt
  DEFINITIONS
    SPINSHEAR_SQL_DIR="${PROJECT_SOURCE_DIR}/schema/sql"
    SPINSHEAR_SCHEMA_DOC="${PROJECT_SOURCE_DIR}/docs/schema.md")
