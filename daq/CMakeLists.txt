add_library(pdrig_daq
  hdf5_handle.cpp)
add_library(pdrig::daq ALIAS pdrig_daq)
target_link_libraries(pdrig_daq
  PUBLIC pdrig::config
  PRIVATE HDF5::HDF5 PkgConfig::FFTW3 PkgConfig::MATIO PkgConfig::SNDFILE Threads::Threads)

# Each sub-folder adds its files to pdrig_daq with target_sources.
add_subdirectory(formats)
add_subdirectory(analysis)
