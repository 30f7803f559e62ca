pdrig_test(test_bed_response LABEL verification
  SOURCES bed_response.cpp
  LIBS pdrig::sim_bed pdrig::config)
add_dependencies(test_bed_response pdrig)  # the energy-balance warning is checked through the CLI
