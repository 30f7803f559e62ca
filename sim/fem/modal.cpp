#include "sim/fem/modal.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <numeric>
#include <stdexcept>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

namespace pdrig::sim::fem {

LinearSolver linear_solver_from_name(const std::string& name) {
  if (name == "cholmod") return LinearSolver::cholmod;
  if (name == "eigen_ldlt") return LinearSolver::eigen_ldlt;
  throw std::invalid_argument("linear solver '" + name + "': expected cholmod or eigen_ldlt");
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// y = (K - s M)^-1 x, the operator Spectra's shift-invert mode needs.
class ShiftInvertOp {
 public:
  using Scalar = double;
  ShiftInvertOp(const SparseMatrix& k, const SparseMatrix& m, LinearSolver solver)
      : k_(k), m_(m), solver_(solver) {}
  Eigen::Index rows() const { return k_.rows(); }
  Eigen::Index cols() const { return k_.cols(); }
  void set_shift(double s) {
    const auto t0 = Clock::now();
    SparseMatrix a = k_ - s * m_;
    if (solver_ == LinearSolver::cholmod) {
      llt_ = std::make_unique<Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>>();
      llt_->cholmod().print = 0;  // failures are reported by the exception below
      // Nested dissection (METIS) only: on 3-D solid meshes it gives ~30 % less fill and half
      // the flops of AMD (gear blank, h = 8 mm: 42M vs 59M factor nonzeros, 34 vs 77 Gflop).
      llt_->cholmod().nmethods = 1;
      llt_->cholmod().method[0].ordering = CHOLMOD_METIS;
      llt_->compute(a);
      factor_nonzeros_ = llt_->cholmod().lnz;
      factor_flops_ = llt_->cholmod().fl;
      if (llt_->info() != Eigen::Success)
        throw std::runtime_error("modal analysis: CHOLMOD Cholesky of K - s M failed (s = " + std::to_string(s) +
                                 "): K - s M is not positive definite; is the shift below the lowest mode, "
                                 "and is the body held or free?");
    } else {
      ldlt_ = std::make_unique<Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower>>();
      ldlt_->compute(a);
      if (ldlt_->info() != Eigen::Success)
        throw std::runtime_error("modal analysis: LDL^T of K - s M failed (s = " + std::to_string(s) + ")");
    }
    factor_seconds_ = seconds_since(t0);
  }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    if (llt_)
      y = llt_->solve(x);
    else
      y = ldlt_->solve(x);
  }
  double factor_seconds() const { return factor_seconds_; }
  double factor_nonzeros() const { return factor_nonzeros_; }
  double factor_flops() const { return factor_flops_; }

 private:
  const SparseMatrix& k_;
  const SparseMatrix& m_;
  LinearSolver solver_;
  std::unique_ptr<Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>> llt_;
  std::unique_ptr<Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower>> ldlt_;
  double factor_seconds_ = 0;
  double factor_nonzeros_ = 0;
  double factor_flops_ = 0;
};

}  // namespace

Eigen::VectorXd rigid_body_vector(const Mesh& mesh, const DofMap& dofs, int d, const Eigen::Vector3d& point) {
  Eigen::VectorXd r(dofs.free_count());
  for (std::size_t i = 0; i < dofs.free_count(); ++i) {
    const int full = dofs.full_of_free[i];
    const int node = full / 3, axis = full % 3;
    if (d < 3) {
      r[i] = axis == d ? 1.0 : 0.0;
    } else {
      const Eigen::Vector3d u = Eigen::Vector3d::Unit(d - 3).cross(mesh.nodes_m[node] - point);
      r[i] = u[axis];
    }
  }
  return r;
}

ModalResult solve_modes(const SystemMatrices& sys, const Mesh& mesh, const ModalOptions& opt) {
  const Eigen::Index n = sys.stiffness.rows();
  if (opt.modes < 1) throw std::invalid_argument("modal analysis: modes = " + std::to_string(opt.modes) + ": must be >= 1");
  if (opt.modes >= n)
    throw std::invalid_argument("modal analysis: modes = " + std::to_string(opt.modes) + ": must be < free DOFs (" +
                                std::to_string(n) + ")");
  const int nev = opt.modes;
  int ncv = opt.subspace > 0 ? opt.subspace : std::max(2 * nev + 1, nev + 20);
  ncv = static_cast<int>(std::min<Eigen::Index>(ncv, n));

  ShiftInvertOp op(sys.stiffness, sys.mass, opt.solver);
  Spectra::SparseSymMatProd<double, Eigen::Lower> bop(sys.mass);
  const auto t0 = Clock::now();
  Spectra::SymGEigsShiftSolver<ShiftInvertOp, Spectra::SparseSymMatProd<double, Eigen::Lower>,
                               Spectra::GEigsMode::ShiftInvert>
      eig(op, bop, nev, ncv, opt.shift_rad2_per_s2);
  ModalResult r;
  r.factor_seconds = op.factor_seconds();
  r.factor_nonzeros = op.factor_nonzeros();
  r.factor_flops = op.factor_flops();
  const auto t1 = Clock::now();
  eig.init();
  eig.compute(Spectra::SortRule::LargestMagn, opt.max_iterations, opt.tolerance);
  if (eig.info() != Spectra::CompInfo::Successful)
    throw std::runtime_error("modal analysis: Lanczos did not converge to " + std::to_string(nev) + " modes in " +
                             std::to_string(opt.max_iterations) + " iterations");
  r.lanczos_seconds = seconds_since(t1);
  (void)t0;
  r.iterations = static_cast<int>(eig.num_iterations());
  r.operations = static_cast<int>(eig.num_operations());
  const Eigen::VectorXd vals = eig.eigenvalues();
  const Eigen::MatrixXd vecs = eig.eigenvectors();
  std::vector<int> order(vals.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return vals[a] < vals[b]; });
  r.eigenvalues_rad2_per_s2.resize(nev);
  r.frequencies_hz.resize(nev);
  r.shapes.resize(n, nev);
  for (int i = 0; i < nev; ++i) {
    const double lam = vals[order[i]];
    r.eigenvalues_rad2_per_s2[i] = lam;
    r.frequencies_hz[i] = std::sqrt(std::max(lam, 0.0)) / (2 * M_PI);
    Eigen::VectorXd phi = vecs.col(order[i]);
    const double mm = phi.dot(symmetric_product(sys.mass, phi));
    phi /= std::sqrt(mm);
    // Sign convention: largest component positive, so shapes are reproducible.
    Eigen::Index imax;
    phi.cwiseAbs().maxCoeff(&imax);
    if (phi[imax] < 0) phi = -phi;
    r.shapes.col(i) = phi;
  }
  r.participation.resize(nev, 6);
  r.effective_mass.resize(nev, 6);
  r.total_mass.resize(6);
  for (int d = 0; d < 6; ++d) {
    const Eigen::VectorXd mr = symmetric_product(sys.mass, rigid_body_vector(mesh, sys.dofs, d, opt.reference_point_m));
    r.total_mass[d] = rigid_body_vector(mesh, sys.dofs, d, opt.reference_point_m).dot(mr);
    for (int i = 0; i < nev; ++i) {
      r.participation(i, d) = r.shapes.col(i).dot(mr);
      r.effective_mass(i, d) = r.participation(i, d) * r.participation(i, d);
    }
  }
  return r;
}

}  // namespace pdrig::sim::fem
