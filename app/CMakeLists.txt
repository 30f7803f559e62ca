# One file per subcommand (cmd_<name>.cpp, a row of the table in commands.cpp), plus shared CLI plumbing.
set(PDRIG_COMMAND_SOURCES
  cmd_analyze.cpp
  cmd_bed_response.cpp
  cmd_calibrate.cpp
  cmd_compare.cpp
  cmd_convert.cpp
  cmd_dem.cpp
  cmd_emulate.cpp
  cmd_export.cpp
  cmd_fem.cpp
  cmd_recover.cpp
  cmd_replay.cpp
  cmd_report.cpp
  cmd_serve.cpp
  cmd_sim.cpp
  cmd_sim_point.cpp
  cmd_sweep.cpp)
add_executable(pdrig
  main.cpp
  commands.cpp
  cli.cpp
  sim_session.cpp
  point_store.cpp
  sweep_plan.cpp
  sweep_local.cpp
  calibration_output.cpp
  dem_result_writer.cpp
  bed_response_output.cpp
  energy_balance_warning.cpp
  ${PDRIG_COMMAND_SOURCES})
target_link_libraries(pdrig PRIVATE pdrig::daq pdrig::daq_export pdrig::config Boost::program_options HDF5::HDF5)
target_link_libraries(pdrig PRIVATE pdrig::sim pdrig::compare pdrig::calibrate)
# pdrig sweep across ranks and machines: Debian's OpenMPI (C API); without it a sweep
# launched under mpirun refuses to run instead of repeating every point on every rank.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_sources(pdrig PRIVATE sweep_mpi.cpp)
  target_link_libraries(pdrig PRIVATE MPI::MPI_C)
  # mpi.h pulls in the deprecated C++ bindings when compiled as C++; only the C API is used.
  target_compile_definitions(pdrig PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
else()
  target_sources(pdrig PRIVATE sweep_no_mpi.cpp)
endif()
# The acquisition daemon (pdrig serve): app/server/*.cpp and the embedded dashboard.
include(server/server.cmake)
