pdrig_test(test_stream_protocol LABEL unit
  SOURCES test_frame_codec.cpp test_text_codec.cpp test_control.cpp test_integrity.cpp test_live_analysis.cpp
  LIBS pdrig::daq_stream)
pdrig_test(test_live_recording LABEL unit
  SOURCES test_live_recording.cpp
  LIBS pdrig::daq)
