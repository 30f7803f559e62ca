# fem_modal_bench: sim/fem modal analysis of the gear blank beside CalculiX on the same mesh.
# Run: nice build/bench/fem/fem_modal_bench [--h 0.008] (needs gmsh and ccx on PATH)
add_executable(fem_modal_bench fem_modal_bench.cpp)
target_link_libraries(fem_modal_bench PRIVATE pdrig::sim_fem)
target_compile_definitions(fem_modal_bench PRIVATE PDRIG_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
