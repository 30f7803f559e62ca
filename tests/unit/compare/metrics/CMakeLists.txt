pdrig_test(test_compare_metrics LABEL unit
  SOURCES test_session_comparison.cpp
  LIBS pdrig::compare)
