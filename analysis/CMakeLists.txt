# spinshear_analysis: theory (Lun, Kanatani), reference curves, fits and g(r) helpers.
# Pure functions, no database (physics.md §6, §8, §9, §10).
find_package(GSL REQUIRED)
find_package(NLopt REQUIRED)

add_library(spinshear_analysis
  src/theory.cpp
  src/kanatani.cpp
  src/reference_curves.cpp
  src/fits.cpp
  src/effective_roughness.cpp
  src/pair_distribution.cpp
)
target_include_directories(spinshear_analysis PUBLIC include)
target_link_libraries(spinshear_analysis
  PUBLIC spinshear_engine
  PRIVATE GSL::gsl NLopt::nlopt spinshear_warnings)
