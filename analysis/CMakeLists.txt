# spinshear_analysis: theory (Lun, Kanatani), reference curves, fits and g(r) helpers (pure
# functions, physics.md §6, §8, §9, §10), and the read side of the stores: collision statistics,
# the study's series analyses, the figure tables of §11 and their gnuplot pictures.
find_package(GSL REQUIRED)
find_package(NLopt REQUIRED)
find_package(tomlplusplus REQUIRED)

add_library(spinshear_analysis
  src/theory.cpp
  src/kanatani.cpp
  src/reference_curves.cpp
  src/fits.cpp
  src/effective_roughness.cpp
  src/pair_distribution.cpp
  src/campaign.cpp
  src/collision_statistics.cpp
  src/run_points.cpp
  src/series_analysis.cpp
  src/figures.cpp
  src/figures/figure1_bagnold_collapse.cpp
  src/figures/figure2_contact_value.cpp
  src/figures/figure3_interference.cpp
  src/figures/figure4_collision_statistics.cpp
  src/figures/figure5_roughness.cpp
  src/figures/figure6_lun_stresses.cpp
  src/figures/figure7_dissipation.cpp
  src/figures/figure8_kanatani.cpp
  src/figures/figure9_structure.cpp
  src/plots.cpp
  src/tables_output.cpp
)
target_include_directories(spinshear_analysis PUBLIC include)
target_link_libraries(spinshear_analysis
  PUBLIC spinshear_engine spinshear_schema spinshear_parameters
  PRIVATE GSL::gsl NLopt::nlopt fmt::fmt tomlplusplus::tomlplusplus spinshear_version
          spinshear_warnings)

# The planning room above the runner and this library (docs/architecture.md).
add_subdirectory(planning)
