pdrig_test(test_gear_dynamics LABEL verification
  SOURCES gear_pair_sdof.cpp gear_backlash_sweep.cpp housing_response.cpp flexible_driver_energy.cpp
  LIBS pdrig::sim_gear)
