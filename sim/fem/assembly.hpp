#pragma once
// Global stiffness K [N/m] and consistent mass M [kg] of a tetrahedral mesh, assembled into
// Eigen sparse matrices over the free degrees of freedom (3 per node, x y z), lower triangle
// only (both symmetric). Boundary conditions: a fixed node set removes those DOFs; bearing
// springs add 3x3 node springs (radial + axial) to K at the bore nodes.
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "sim/fem/mesh.hpp"
#include "sim/fem/tet_element.hpp"

namespace pdrig::sim::fem {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

/// Full DOF (3*node + axis) <-> free DOF numbering.
struct DofMap {
  std::vector<int> free_of_full;  // -1 for a fixed DOF
  std::vector<int> full_of_free;
  std::size_t full_count() const { return free_of_full.size(); }
  std::size_t free_count() const { return full_of_free.size(); }
  /// All DOFs free except the three of every node in fixed_nodes.
  static DofMap fix_nodes(std::size_t node_count, const std::vector<int>& fixed_nodes);
  /// Free vector -> full vector (fixed DOFs 0).
  Eigen::VectorXd expand(const Eigen::Ref<const Eigen::VectorXd>& free) const;
};

/// A linear spring from a node to ground: force = -stiffness * u [N/m, global axes].
struct NodeSpring {
  int node;
  Eigen::Matrix3d stiffness_n_per_m;
};

/// Bearing at the bore: total radial stiffness k_r (the same in every lateral direction)
/// and axial stiffness k_a, shared equally by the n bore nodes: node spring
/// (2 k_r / n) r r^T + (k_a / n) a a^T with r the radial unit vector from the axis and a the
/// axis. For nodes spread evenly round the bore the sum of r r^T is (n/2)(I - a a^T), so a
/// rigid lateral shift sees k_r. Axis through axis_point_m along axis_direction.
std::vector<NodeSpring> bearing_springs(const Mesh& mesh, const std::vector<int>& bore_nodes,
                                        double radial_stiffness_n_per_m, double axial_stiffness_n_per_m,
                                        const Eigen::Vector3d& axis_point_m = Eigen::Vector3d::Zero(),
                                        const Eigen::Vector3d& axis_direction = Eigen::Vector3d::UnitZ());

struct SystemMatrices {
  SparseMatrix stiffness;  // lower triangle, free DOFs [N/m]
  SparseMatrix mass;       // lower triangle, free DOFs [kg]
  DofMap dofs;
};

/// Assembles K and M; progress(done, total) is called now and then (may be empty).
SystemMatrices assemble(const Mesh& mesh, const Material& material, const DofMap& dofs,
                        const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Adds node springs to the stiffness (springs on fixed DOFs are dropped).
void add_springs(SystemMatrices& system, const std::vector<NodeSpring>& springs);

/// y = A x for a lower-triangle-stored symmetric matrix.
Eigen::VectorXd symmetric_product(const SparseMatrix& lower, const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace pdrig::sim::fem
