# Gear-pair dynamics: involute geometry, mesh stiffness, lumped 6-DOF model, integrator.
add_library(pdrig_sim_gear
  gear_geometry.cpp
  mesh_stiffness.cpp
  dormand_prince.cpp
  housing.cpp
  gear_pair_model.cpp
  gear_case.cpp
  gear_response.cpp
  sensor_record.cpp)
add_library(pdrig::sim_gear ALIAS pdrig_sim_gear)
target_link_libraries(pdrig_sim_gear PUBLIC pdrig::config Eigen3::Eigen)
