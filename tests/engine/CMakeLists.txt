spinshear_test_suite(engine
  SOURCES
    box_test.cpp
    scene_test.cpp
    initial_state_test.cpp
    forces_test.cpp
    binary_collision_test.cpp
    conservation_test.cpp
    steady_state_test.cpp
    determinism_test.cpp
    statistics_test.cpp
    contact_value_test.cpp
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
    bond_order_test.cpp
    sample_beside_test.cpp
  LINK spinshear_engine quadmath)
# The thread team is internal to the engine; its test reads the engine's own header.
target_include_directories(engine_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
