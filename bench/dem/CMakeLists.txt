# dem_bench: pdrig's DEM on the particle-damper workload beside LIGGGHTS (Debian package),
# one case (damper_bench.json; liggghts_deck.py writes the peer's deck from it), the same
# settled bed and mesh (docs/datasets.md, "Benchmark inputs"); 1 and 2 threads.
# Run: nice build/bench/dem/dem_bench [--geom full|slice] [--stiffness 1|0.01] [--nwarm N --nprod N]
add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE pdrig::sim_dem)
target_compile_definitions(dem_bench PRIVATE PDRIG_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                                              PDRIG_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# cache_probe: the machine's streaming read rate and dependent-load latency by working-set
# size, for reading dem_bench's full-damper figures (README.md, "What limits the full damper").
add_executable(cache_probe cache_probe.cpp)
target_compile_options(cache_probe PRIVATE -O2)
