pdrig_test(test_study_table LABEL unit
  SOURCES test_study_table.cpp
  LIBS pdrig::daq)
