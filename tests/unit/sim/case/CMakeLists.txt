pdrig_test(test_sim_case_unit LABEL unit
  SOURCES test_anti_alias.cpp
  LIBS pdrig::sim_case)
