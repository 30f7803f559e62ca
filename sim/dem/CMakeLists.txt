# pdrig::sim_dem: discrete-element engine for the particle damper (PHYSICS.md sections 3-4).
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_library(pdrig_sim_dem
  material.cpp
  wall_mesh.cpp
  sphere_triangle.cpp
  engine.cpp
  scenario.cpp
  vtk_writer.cpp
  contact/tangential.cpp
  contact/hertz_mindlin.cpp
  contact/linear_spring_dashpot.cpp
  contact/registry.cpp)
add_library(pdrig::sim_dem ALIAS pdrig_sim_dem)
target_include_directories(pdrig_sim_dem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(pdrig_sim_dem PUBLIC pdrig::config Eigen3::Eigen OpenMP::OpenMP_CXX)
# The force loop is the hot path of every damper run.
target_compile_options(pdrig_sim_dem PRIVATE -O3)
