pdrig_test(test_sim_dem LABEL unit
  SOURCES test_contact_kernels.cpp test_wall_mesh.cpp test_engine.cpp
  LIBS pdrig::sim_dem)
