pdrig_test(test_coupling LABEL verification
  SOURCES coupling_convergence.cpp
  LIBS pdrig::sim_coupling)
