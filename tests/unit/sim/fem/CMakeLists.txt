# OpenMP: test_gear_body checks that meshing keeps the caller's thread count.
find_package(OpenMP REQUIRED COMPONENTS CXX)
pdrig_test(test_sim_fem LABEL unit
  SOURCES test_tet_element.cpp test_assembly_modal.cpp test_load_mapping.cpp test_mode_superposition.cpp
          test_mesh_io.cpp test_wall_surface.cpp test_gear_body.cpp
  LIBS pdrig::sim_fem OpenMP::OpenMP_CXX)
