pdrig_test(test_analyze_cli LABEL verification
  SOURCES test_analyze_cli.cpp peak_amplitude.cpp
  LIBS pdrig::daq nlohmann_json::nlohmann_json)
add_dependencies(test_analyze_cli pdrig)
