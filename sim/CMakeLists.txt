# pdrig::sim: the coupled simulator (PHYSICS.md). Each sub-folder (dem/, fem/, gear/,
# coupling/, case/) builds its own library pdrig::sim_<part>; pdrig::sim ties together the
# parts present. sim never depends on daq: it returns responses in memory.
add_library(pdrig_sim INTERFACE)
add_library(pdrig::sim ALIAS pdrig_sim)
foreach(part IN ITEMS dem fem gear coupling case)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
    target_link_libraries(pdrig_sim INTERFACE pdrig::sim_${part})
  endif()
endforeach()
