# pdrig::daq_recorder: the live recorder (per-sensor queues, run schedule, the
# recorder thread) that `pdrig serve` and the simulator's live sessions share; it
# writes through pdrig::daq's RecordingWriter.
add_library(pdrig_daq_recorder
  sample_queue.cpp
  run_schedule.cpp
  recorder.cpp)
add_library(pdrig::daq_recorder ALIAS pdrig_daq_recorder)
target_include_directories(pdrig_daq_recorder PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pdrig_daq_recorder PUBLIC pdrig::daq pdrig::daq_stream Threads::Threads)
