pdrig_test(test_calibrate LABEL verification
  SOURCES test_calibrate.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_calibrate pdrig)
