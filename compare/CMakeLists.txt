# pdrig::compare: pairing of measured and simulated runs, metrics, reports.
# The library is defined in compare/sources.cmake once it has sources.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
endif()
