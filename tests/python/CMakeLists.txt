# The Python module from the build tree (PYTHONPATH=BUILD/python) on Debian's /usr/bin/python3:
# each file is one unittest module, named python.<Suite> (ctest -R python). They run the built
# spinshear beside the module, so the two are compared on the same stores and runs.
set(python_tests
  Module:test_module.py
  Stores:test_stores.py
  Simulate:test_simulate.py
  Campaign:test_campaign.py
  Notebook:test_notebook.py
  DenseAccuracy:test_dense_accuracy.py)
foreach(entry ${python_tests})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 suite)
  list(GET parts 1 file)
  add_test(NAME python.${suite}
    COMMAND ${Python3_EXECUTABLE} -m unittest -v ${file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${suite} PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SPINSHEAR_BINARY=$<TARGET_FILE:spinshear>;SPINSHEAR_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
