# Tests mirror the source tree; every folder with a CMakeLists.txt is added.
file(GLOB_RECURSE test_lists ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT test_lists)
foreach(f ${test_lists})
  get_filename_component(d ${f} DIRECTORY)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${d})
  # only add leaf-level folders that are not inside another added folder
  add_subdirectory(${d} ${CMAKE_CURRENT_BINARY_DIR}/${rel})
endforeach()
