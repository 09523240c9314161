# The Python module `spinshear` (docs/python.md): the package python/spinshear/ (its Python
# side: DataFrames, keyword arguments, progress bars, docstrings) around the extension
# spinshear._core, which binds the libraries below (pybind11). Everything the module computes is
# the libraries' code; the package only turns their arrays into DataFrames and their errors into
# Python's exceptions.
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/spinshear)

pybind11_add_module(spinshear_python_core MODULE src/module.cpp src/campaign.cpp)
set_target_properties(spinshear_python_core PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(spinshear_python_core PRIVATE spinshear_engine spinshear_schema
  spinshear_runner spinshear_analysis spinshear_planning spinshear_apps_output spinshear_version
  fmt::fmt spinshear_warnings)

# The package's Python files, copied beside the extension, so that PYTHONPATH=BUILD/python
# imports the module from the build tree (the tests do).
set(python_sources __init__.py _campaign.py)
set(copied)
foreach(source ${python_sources})
  add_custom_command(OUTPUT ${package_dir}/${source}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/spinshear/${source}
            ${package_dir}/${source}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spinshear/${source}
    VERBATIM)
  list(APPEND copied ${package_dir}/${source})
endforeach()
add_custom_target(spinshear_python ALL DEPENDS ${copied} spinshear_python_core)

# Installed in Debian's layout for python3 modules, lib/python3/dist-packages under the prefix:
# with the prefix /usr (the Debian package, cmake/package.cmake) that is on the path of Debian's
# /usr/bin/python3; under another prefix, PYTHONPATH names it (docs/python.md).
set(SPINSHEAR_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python package is installed, relative to the prefix")
install(TARGETS spinshear_python_core LIBRARY DESTINATION ${SPINSHEAR_PYTHON_INSTALL_DIR}/spinshear)
list(TRANSFORM python_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/spinshear/)
install(FILES ${python_sources} DESTINATION ${SPINSHEAR_PYTHON_INSTALL_DIR}/spinshear)
