pdrig_test(test_coupling LABEL verification
  SOURCES coupling_convergence.cpp
  LIBS pdrig::sim_coupling)
pdrig_test(test_prescribed_frame LABEL verification
  SOURCES prescribed_frame.cpp
  LIBS pdrig::sim_dem nlohmann_json::nlohmann_json)
pdrig_test(test_driven_gear_damper LABEL verification
  SOURCES driven_gear_damper.cpp
  LIBS pdrig::sim_coupling pdrig::sim_gear pdrig::config)
pdrig_test(test_coupled_energy_balance LABEL verification
  SOURCES coupled_energy_balance.cpp
  LIBS pdrig::sim_coupling pdrig::sim_gear pdrig::config)
pdrig_test(test_wall_gamma LABEL verification
  SOURCES wall_gamma.cpp
  LIBS pdrig::sim_coupling pdrig::config)
pdrig_test(test_frozen_bed LABEL verification
  SOURCES frozen_bed.cpp
  LIBS pdrig::sim_coupling)
