pdrig_test(verify_fem LABEL verification
  SOURCES cantilever_modes.cpp gear_blank_vs_calculix.cpp annular_plate_modes.cpp fem_mesh_surface_cli.cpp
  LIBS pdrig::sim_fem)
add_dependencies(verify_fem pdrig)
# The cavity wall as DEM walls.
pdrig_test(verify_fem_dem LABEL verification
  SOURCES cavity_feeds_dem.cpp
  LIBS pdrig::sim_fem pdrig::sim_dem)
