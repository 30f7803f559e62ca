# stream_load_bench: N sensors streaming binary frames into a real `pdrig serve` over
# loopback, beside a raw loopback TCP sink (the peer) moving the same bytes.
# Run: build/bench/stream/stream_load_bench [--sensors 64] [--rate 25600] [--seconds 10] [--max]
add_executable(stream_load_bench stream_load_bench.cpp)
target_link_libraries(stream_load_bench PRIVATE pdrig::daq_stream Boost::boost nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(stream_load_bench PRIVATE PDRIG_BINARY="$<TARGET_FILE:pdrig>")
add_dependencies(stream_load_bench pdrig)
