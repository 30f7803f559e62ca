# Unit tests mirror the source folders: tests/unit/<folder>/<area>/CMakeLists.txt.
add_subdirectory(config)
add_subdirectory(daq)
foreach(folder IN ITEMS sim compare)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
