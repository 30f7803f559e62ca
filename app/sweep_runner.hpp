#pragma once
// Running a sweep's unfinished points: on threads of one process (run_points_local), or
// one point per rank at a time under mpirun (run_points_mpi, Debian's OpenMPI). Under
// MPI rank 0 owns the point store: the other ranks send each finished point to it as
// the bytes of its point file, so ranks on other machines need no shared folder, and
// rank 0 stores every point as it arrives (a killed sweep keeps what was done).
#include <string>
#include <vector>

#include "app/sweep_plan.hpp"

namespace pdrig::app {

struct SweepRunOptions {
  int jobs = 1;                 ///< points at once (local)
  int threads_per_point = 1;    ///< DEM OpenMP threads per point (local)
  bool progress = true;
};

/// Failed points, "label: message".
using SweepFailures = std::vector<std::string>;

SweepFailures run_points_local(const sim::SimCase& c, const SweepPlan& plan, const std::vector<std::size_t>& todo,
                               const SweepRunOptions& o);

/// True when this process was started by mpirun/mpiexec with more than one rank.
bool launched_under_mpi();

struct MpiSweepOutcome {
  int rank = 0, size = 1;
  SweepFailures failures;       ///< all ranks' failures (rank 0 only)
};

/// Collective: every rank calls it with the same plan. Rank 0 decides which points are
/// unfinished (`finished_points`) and shares the list. Throws when pdrig was built
/// without MPI.
MpiSweepOutcome run_points_mpi(const sim::SimCase& c, const SweepPlan& plan, const SweepRunOptions& o);

}  // namespace pdrig::app
