#pragma once
// Isoparametric Tet4 / Tet10 elements for linear isotropic elasticity.
// Reference tetrahedron: 0 <= xi, eta, zeta, xi + eta + zeta <= 1 (volume 1/6);
// barycentric L0 = 1 - xi - eta - zeta, L1 = xi, L2 = eta, L3 = zeta.
// Shape functions: Tet4 N_a = L_a; Tet10 N_a = L_a (2 L_a - 1) at vertices and
// N = 4 L_a L_b at the mid-side node of edge ab (Zienkiewicz & Taylor, vol. 1, ch. 6).
// Quadrature (stated because the verification against CalculiX depends on it):
//   stiffness  Tet4: 1 point (B constant, exact);
//              Tet10: 4-point degree-2 rule (exact for straight-sided elements, where B^T D B
//              is quadratic; the rule CalculiX uses for C3D10);
//   mass       Tet4: 4-point degree-2 rule (N_a N_b quadratic, exact);
//              Tet10: collapsed Gauss product rule exact to degree 4 (N_a N_b quartic), 4x3x3 points.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "sim/fem/mesh.hpp"

namespace pdrig::sim::fem {

struct QuadraturePoint {
  Eigen::Vector3d xi;  // reference coordinates
  double weight;       // sums to 1/6 over a rule
};

/// Keast's symmetric 4-point rule, exact for polynomials of degree <= 2.
const std::vector<QuadraturePoint>& tet_rule_degree2();
/// Conical (Duffy-collapsed) Gauss-Legendre product rule exact for polynomials of degree <= degree.
std::vector<QuadraturePoint> tet_rule_collapsed(int degree);

/// Shape function values N (npe) and reference derivatives dN (npe x 3) at xi.
void shape_functions(ElementType type, const Eigen::Vector3d& xi, Eigen::VectorXd& n,
                     Eigen::MatrixXd& dn_dxi);

/// Isotropic linear-elastic material [Pa, -, kg/m^3].
struct Material {
  double youngs_modulus_pa = 0;
  double poisson_ratio = 0;
  double density_kg_per_m3 = 0;
  /// Throws std::invalid_argument naming the bad value (E > 0, -1 < nu < 0.5, rho > 0).
  void check() const;
};

/// Element stiffness and consistent mass, 3*npe square, DOF order (node0 x,y,z, node1 ...).
/// x: npe node positions. Throws MeshError (with the element index) for a Jacobian <= 0.
void element_matrices(ElementType type, const Eigen::Vector3d* x, const Material& material,
                      Eigen::MatrixXd& ke, Eigen::MatrixXd& me, long element_label);

}  // namespace pdrig::sim::fem
