# The flexible gear body in the coupling loop (sim/coupling/flexible_gear.hpp).
pdrig_test(verify_flexible_body LABEL verification
  SOURCES flexible_body.cpp
  LIBS pdrig::sim_coupling pdrig::sim_fem pdrig::config)
# The two-way flexible driver (modes inside the gear ODE).
pdrig_test(verify_flexible_two_way LABEL verification
  SOURCES two_way.cpp
  LIBS pdrig::sim_coupling pdrig::sim_fem pdrig::config)
# Not a test: prints the clamped frequencies and build time of a gear body JSON.
add_executable(flexible_body_report flexible_body_report.cpp)
target_link_libraries(flexible_body_report PRIVATE pdrig::sim_coupling)
target_include_directories(flexible_body_report PRIVATE ${PROJECT_SOURCE_DIR})
# The DEM walls following the rigid part of the cavity's elastic motion.
pdrig_test(verify_elastic_walls LABEL verification
  SOURCES elastic_walls.cpp
  LIBS pdrig::sim_coupling pdrig::sim_fem pdrig::sim_dem pdrig::config)
# Not a test: the natural frequencies of a case's linearised gear model, rigid driver and two way.
add_executable(coupled_modes_report coupled_modes_report.cpp)
target_link_libraries(coupled_modes_report PRIVATE pdrig::sim_case pdrig::sim_coupling)
target_include_directories(coupled_modes_report PRIVATE ${PROJECT_SOURCE_DIR})
