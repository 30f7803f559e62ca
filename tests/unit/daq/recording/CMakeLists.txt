pdrig_test(test_recording LABEL unit
  SOURCES test_recording.cpp
  LIBS pdrig::daq)
