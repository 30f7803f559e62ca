pdrig_test(test_sim_dem LABEL unit
  SOURCES test_contact_kernels.cpp test_wall_mesh.cpp test_engine.cpp
  LIBS pdrig::sim_dem)
# The batched contact kernel is compared bit for bit with the scalar law: no FMA
# contraction in the test's own arithmetic either (as in the library).
target_compile_options(test_sim_dem PRIVATE -ffp-contract=off)
