pdrig_test(test_daq_analysis LABEL unit
  SOURCES test_window.cpp test_welch.cpp test_channel_stats.cpp test_band_rms.cpp
          test_peaks.cpp test_gear_lines.cpp
  LIBS pdrig::daq_analysis)
