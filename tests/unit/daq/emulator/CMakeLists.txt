# pdrig::daq_emulator: damper curve, streaming emulator, JSON reader.
pdrig_test(test_daq_emulator LABEL unit
  SOURCES test_damper_model.cpp test_bench_emulator.cpp test_emulator_spectrum.cpp
          test_emulator_params.cpp
  LIBS pdrig::daq_emulator)
