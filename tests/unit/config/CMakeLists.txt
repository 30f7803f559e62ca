pdrig_test(test_config LABEL unit
  SOURCES test_params.cpp test_units.cpp test_analysis_config.cpp test_overrides.cpp
  LIBS pdrig::config)
