# pdrig::daq_recorder: the live recorder (per-sensor queues, run schedule, the
# recorder thread) that `pdrig serve` and the simulator's live sessions share; it
# writes through pdrig::daq's RecordingWriter and a session journal (journal_*,
# live_session), from which session_recovery rebuilds a session cut short.
add_library(pdrig_daq_recorder
  sample_queue.cpp
  run_schedule.cpp
  recorder.cpp
  journal_json.cpp
  journal_writer.cpp
  journal_reader.cpp
  live_session.cpp
  session_recovery.cpp)
add_library(pdrig::daq_recorder ALIAS pdrig_daq_recorder)
target_include_directories(pdrig_daq_recorder PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pdrig_daq_recorder PUBLIC pdrig::daq pdrig::daq_stream Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
