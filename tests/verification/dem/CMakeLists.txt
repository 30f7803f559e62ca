pdrig_test(test_dem_verification LABEL verification
  SOURCES normal_impact.cpp oblique_and_energy.cpp packing.cpp time_step_stability.cpp
  LIBS pdrig::sim_dem)
pdrig_test(test_dem_command LABEL verification
  SOURCES dem_command.cpp)
add_dependencies(test_dem_command pdrig)
