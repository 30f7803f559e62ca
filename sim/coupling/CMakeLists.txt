# Co-simulation loop of the gear pair and the damper (docs/model.md section 7), with the
# flexible finite-element gear body (flexible_body, flexible_gear).
add_library(pdrig_sim_coupling
  coupled_simulation.cpp
  dem_damper.cpp
  flexible_body.cpp
  flexible_gear.cpp
  frozen_bed.cpp
  wall_gamma_meter.cpp)
add_library(pdrig::sim_coupling ALIAS pdrig_sim_coupling)
target_link_libraries(pdrig_sim_coupling PUBLIC pdrig::sim_gear pdrig::sim_dem pdrig::sim_fem nlohmann_json::nlohmann_json)
