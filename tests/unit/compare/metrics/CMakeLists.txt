pdrig_test(test_compare_metrics LABEL unit
  SOURCES test_session_comparison.cpp test_calibration_objective.cpp test_sensor_response.cpp
  LIBS pdrig::compare)
