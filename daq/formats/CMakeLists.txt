# Importers: one file pair per format (text, MAT, WAV).
add_library(pdrig_daq_formats
  placeholder.cpp)
add_library(pdrig::daq_formats ALIAS pdrig_daq_formats)
target_link_libraries(pdrig_daq_formats
  PUBLIC pdrig::config
  PRIVATE PkgConfig::MATIO PkgConfig::SNDFILE)
