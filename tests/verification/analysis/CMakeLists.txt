# Closed-form checks of the analysis library, one file per property.
pdrig_test(verify_daq_analysis LABEL verification
  SOURCES sine_rms.cpp parseval.cpp flattop_amplitude.cpp band_rms_two_tone.cpp
          velocity_rms_sine.cpp peak_interpolation.cpp
  LIBS pdrig::daq_analysis)
# scipy.signal.welch / get_window as the oracle (tests/oracle/welch_oracle.py).
pdrig_test(verify_welch_oracle LABEL verification
  SOURCES welch_oracle.cpp
  LIBS pdrig::daq_analysis)
