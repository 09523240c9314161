add_executable(engine_tests
  box_test.cpp
  scene_test.cpp
  initial_state_test.cpp
  forces_test.cpp
  binary_collision_test.cpp
  conservation_test.cpp
  steady_state_test.cpp
  determinism_test.cpp
  statistics_test.cpp
  hard_cases_test.cpp
  checkpoint_test.cpp
  tracking_test.cpp
  energy_books_test.cpp
  threads_test.cpp
  cell_order_test.cpp
  vector_paths_test.cpp
  thread_team_test.cpp
  contact_laws_test.cpp
  contact_history_test.cpp
)
target_link_libraries(engine_tests PRIVATE spinshear_engine spinshear_test_support GTest::gtest_main
  quadmath spinshear_warnings)
# The thread team is internal to the engine; its test reads the engine's own header.
target_include_directories(engine_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
gtest_discover_tests(engine_tests TEST_PREFIX "engine." DISCOVERY_TIMEOUT 60)
