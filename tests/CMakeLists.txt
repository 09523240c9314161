# The suites by room (docs/architecture.md), each named <room>_tests with its tests named
# <room>.<Suite>.<Test>, all on the one support library.
add_subdirectory(support)
foreach(component engine interchange parameters schema runner analysis planning apps package)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
