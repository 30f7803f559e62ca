pdrig_test(test_config LABEL unit
  SOURCES test_params.cpp test_units.cpp
  LIBS pdrig::config)
