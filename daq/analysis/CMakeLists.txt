# Signal analysis: windows, Welch PSD, RMS statistics, peaks and gear-mesh lines.
add_library(pdrig_daq_analysis
  detrend.cpp
  window.cpp
  spectrum.cpp
  welch.cpp)
add_library(pdrig::daq_analysis ALIAS pdrig_daq_analysis)
target_link_libraries(pdrig_daq_analysis
  PUBLIC pdrig::config
  PRIVATE PkgConfig::FFTW3)
