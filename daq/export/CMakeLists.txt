# pdrig export: sessions -> UFF58, MAT, WAV, CSV (one file per format).
add_library(pdrig_daq_export
  session_export.cpp
  uff58_export.cpp
  mat_export.cpp
  wav_export.cpp
  csv_export.cpp)
add_library(pdrig::daq_export ALIAS pdrig_daq_export)
target_link_libraries(pdrig_daq_export
  PUBLIC pdrig::daq
  PRIVATE PkgConfig::MATIO PkgConfig::SNDFILE)
