pdrig_test(test_session_journal LABEL unit
  SOURCES test_session_journal.cpp
  LIBS pdrig::daq_recorder)
