#pragma once
// Modal analysis: the lowest N eigenpairs of K phi = w^2 M phi (free DOFs), by shift-invert
// Lanczos (Spectra's SymGEigsShiftSolver, ShiftInvert mode: eigenvalues of (K - s M)^-1 M)
// over a sparse factorisation of K - s M (CHOLMOD supernodal Cholesky, or Eigen's
// SimplicialLDLT). Shapes are mass-normalised (phi^T M phi = 1). Participation factor
// Gamma_rd = phi_r^T M r_d and effective modal mass Gamma_rd^2 [kg, or kg m^2 for rotations]
// for the rigid-body influence vectors r_d of translation x, y, z and rotation about x, y, z
// through reference_point_m, over the free DOFs (the sum over all modes is r_d^T M r_d).
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "sim/fem/assembly.hpp"

namespace pdrig::sim::fem {

enum class LinearSolver {
  cholmod,     // CHOLMOD supernodal LL^T: needs K - s M positive definite (s below the lowest mode)
  eigen_ldlt,  // Eigen SimplicialLDLT: any shift that is not an eigenvalue
};
LinearSolver linear_solver_from_name(const std::string& name);  // "cholmod" | "eigen_ldlt"

struct ModalOptions {
  int modes = 20;
  /// Shift s [rad^2/s^2]. Slightly negative by default so that K - s M is positive definite
  /// even for a free body (rigid modes at 0).
  double shift_rad2_per_s2 = -std::pow(2 * M_PI * 1.0, 2);
  LinearSolver solver = LinearSolver::cholmod;
  int subspace = 0;  // Lanczos basis size; 0: max(2 N + 1, N + 20)
  double tolerance = 1e-10;
  int max_iterations = 1000;
  Eigen::Vector3d reference_point_m = Eigen::Vector3d::Zero();
};

struct ModalResult {
  Eigen::VectorXd eigenvalues_rad2_per_s2;  // w^2, ascending
  Eigen::VectorXd frequencies_hz;           // w / 2 pi
  Eigen::MatrixXd shapes;                   // free DOFs x modes, mass-normalised
  Eigen::MatrixXd participation;            // modes x 6 (x, y, z, rx, ry, rz)
  Eigen::MatrixXd effective_mass;           // modes x 6 [kg | kg m^2]
  Eigen::VectorXd total_mass;               // 6: r_d^T M r_d
  double factor_seconds = 0;
  double factor_nonzeros = 0;  // nonzeros of the Cholesky factor (CHOLMOD only)
  double factor_flops = 0;     // floating-point operations of the factorisation (CHOLMOD only)
  double lanczos_seconds = 0;
  int iterations = 0;  // Lanczos restarts
  int operations = 0;  // solves with K - s M
};

/// Throws std::runtime_error when the factorisation fails or Lanczos does not converge.
ModalResult solve_modes(const SystemMatrices& system, const Mesh& mesh, const ModalOptions& options);

/// Rigid-body influence vector over the free DOFs: d = 0..2 translation, 3..5 rotation
/// (small angle) about the axis d-3 through point.
Eigen::VectorXd rigid_body_vector(const Mesh& mesh, const DofMap& dofs, int d, const Eigen::Vector3d& point);

}  // namespace pdrig::sim::fem
