// Built when CMake finds no MPI: a sweep launched under mpirun says so instead of
// running every point on every rank.
#include <stdexcept>

#include "app/sweep_runner.hpp"

namespace pdrig::app {

MpiSweepOutcome run_points_mpi(const sim::SimCase&, const SweepPlan&, const SweepRunOptions&) {
  throw std::runtime_error("pdrig sweep was launched under mpirun, but this pdrig was built without MPI "
                           "(install libopenmpi-dev and rebuild, or run the sweep without mpirun)");
}

}  // namespace pdrig::app
