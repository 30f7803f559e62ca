pdrig_test(test_sim_gear LABEL unit
  SOURCES test_gear_geometry.cpp test_mesh_stiffness.cpp
  LIBS pdrig::sim_gear)
