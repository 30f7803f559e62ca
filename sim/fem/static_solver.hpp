#pragma once
// Static solves K u = f over the free DOFs of an assembled system (sim/fem/assembly.hpp):
// linear elasticity, K symmetric positive definite, so the body must be held (e.g. clamped
// at its bore). One CHOLMOD supernodal Cholesky factorisation (nested-dissection ordering,
// as sim/fem/modal.cpp) serves every right-hand side. Units: forces [N] -> displacements [m].
// Not thread-safe (CHOLMOD's workspace): one solver per thread.
#include <memory>

#include <Eigen/Core>

#include "sim/fem/assembly.hpp"

namespace pdrig::sim::fem {

class StaticSolver {
 public:
  /// Factorises the lower-stored stiffness; throws std::runtime_error when K is not
  /// positive definite (a free body, or a mechanism).
  explicit StaticSolver(const SparseMatrix& stiffness_lower);
  ~StaticSolver();
  StaticSolver(const StaticSolver&) = delete;
  StaticSolver& operator=(const StaticSolver&) = delete;
  /// Displacements [m] for the load columns f [N] (free DOFs x loads).
  Eigen::MatrixXd solve(const Eigen::MatrixXd& f) const;
  double factor_seconds() const { return factor_seconds_; }

 private:
  struct Factor;
  std::unique_ptr<Factor> factor_;
  double factor_seconds_ = 0;
};

}  // namespace pdrig::sim::fem
