pdrig_test(test_sim_cli LABEL verification
  SOURCES test_sim_cli.cpp
  LIBS pdrig::daq nlohmann_json::nlohmann_json)
add_dependencies(test_sim_cli pdrig)
