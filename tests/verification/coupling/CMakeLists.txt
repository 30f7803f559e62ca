pdrig_test(test_coupling LABEL verification
  SOURCES coupling_convergence.cpp
  LIBS pdrig::sim_coupling)
pdrig_test(test_prescribed_frame LABEL verification
  SOURCES prescribed_frame.cpp
  LIBS pdrig::sim_dem nlohmann_json::nlohmann_json)
