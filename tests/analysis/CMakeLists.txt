# GoogleTest suite of the analysis library (theory, reference curves, fits, g(r), β_eff) and of
# its read side: collision statistics by SQL, figure tables, and the `spinshear tables` and
# `spinshear fit` commands on small real stores (subprocesses of the built binary).
find_package(GSL REQUIRED)  # the tests integrate densities with GSL's QAGS
find_package(nlohmann_json REQUIRED)

spinshear_test_suite(analysis RUNS_BINARY
  SOURCES
    theory_test.cpp
    kanatani_test.cpp
    reference_curves_test.cpp
    fits_test.cpp
    pair_distribution_test.cpp
    block_average_test.cpp
    effective_roughness_test.cpp
    collision_statistics_test.cpp
    collision_sums_test.cpp
    figures_test.cpp
    plot_scripts_test.cpp
    tables_cli_test.cpp
    structure_test.cpp
    restitution_test.cpp
    contact_law_series_test.cpp
    study_series_test.cpp
    scripts_test.cpp
  LINK spinshear_analysis spinshear_runner spinshear_schema spinshear_engine spinshear_version
    GSL::gsl nlohmann_json::nlohmann_json
  DEFINITIONS
    SPINSHEAR_ANALYSIS_DOC="${PROJECT_SOURCE_DIR}/docs/analysis.md"
    SPINSHEAR_PYTHON_DOC="${PROJECT_SOURCE_DIR}/docs/python.md"
    SPINSHEAR_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns"
    SPINSHEAR_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
