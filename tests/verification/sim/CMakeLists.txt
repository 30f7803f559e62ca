pdrig_test(test_sim_cli LABEL verification
  SOURCES test_sim_cli.cpp
  LIBS pdrig::daq nlohmann_json::nlohmann_json)
add_dependencies(test_sim_cli pdrig)
pdrig_test(test_anti_alias_sim LABEL verification
  SOURCES test_anti_alias_sim.cpp
  LIBS pdrig::sim_case)
