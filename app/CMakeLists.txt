# One file per subcommand (cmd_<name>.cpp, self-registering), plus shared CLI plumbing.
file(GLOB PDRIG_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(pdrig
  main.cpp
  commands.cpp
  cli.cpp
  ${PDRIG_COMMAND_SOURCES})
target_link_libraries(pdrig PRIVATE pdrig::daq pdrig::config Boost::program_options HDF5::HDF5)
# Libraries added by later folders (sim, compare) link here when present.
foreach(lib IN ITEMS pdrig::sim pdrig::compare)
  if(TARGET ${lib})
    target_link_libraries(pdrig PRIVATE ${lib})
  endif()
endforeach()
# The acquisition daemon (pdrig serve): app/server/*.cpp and the embedded dashboard.
include(server/server.cmake)
