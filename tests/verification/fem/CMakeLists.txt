pdrig_test(verify_fem LABEL verification
  SOURCES cantilever_modes.cpp gear_blank_vs_calculix.cpp
  LIBS pdrig::sim_fem)
add_dependencies(verify_fem pdrig)
