#include "sim/fem/static_solver.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

#include <Eigen/CholmodSupport>

namespace pdrig::sim::fem {

struct StaticSolver::Factor {
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> llt;
};

StaticSolver::StaticSolver(const SparseMatrix& k) : factor_(std::make_unique<Factor>()) {
  const auto t0 = std::chrono::steady_clock::now();
  auto& llt = factor_->llt;
  llt.cholmod().print = 0;  // failures are reported by the exception below
  llt.cholmod().nmethods = 1;
  llt.cholmod().method[0].ordering = CHOLMOD_METIS;
  llt.compute(k);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("static solve: CHOLMOD Cholesky of K (" + std::to_string(k.rows()) +
                             " free DOFs) failed: K is not positive definite; is the body held?");
  factor_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

StaticSolver::~StaticSolver() = default;

Eigen::MatrixXd StaticSolver::solve(const Eigen::MatrixXd& f) const {
  if (f.rows() != factor_->llt.rows())
    throw std::invalid_argument("static solve: load has " + std::to_string(f.rows()) + " rows, K has " +
                                std::to_string(factor_->llt.rows()) + " free DOFs");
  return factor_->llt.solve(f);
}

}  // namespace pdrig::sim::fem
