// Element-level checks against closed forms: quadrature exactness on monomials
// (int_T x^a y^b z^c = a! b! c! / (a+b+c+3)!), partition of unity, rigid-body modes in the
// null space of K_e, and element mass = rho V.
#include <cmath>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "sim/fem/tet_element.hpp"

namespace pdrig::sim::fem {
namespace {

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

double exact_monomial(int a, int b, int c) {
  return factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3);
}

double integrate(const std::vector<QuadraturePoint>& rule, int a, int b, int c) {
  double s = 0;
  for (const auto& q : rule) s += q.weight * std::pow(q.xi[0], a) * std::pow(q.xi[1], b) * std::pow(q.xi[2], c);
  return s;
}

TEST(TetQuadrature, degree2_rule_integrates_quadratics_exactly) {
  for (int a = 0; a <= 2; ++a)
    for (int b = 0; a + b <= 2; ++b)
      for (int c = 0; a + b + c <= 2; ++c)
        EXPECT_NEAR(integrate(tet_rule_degree2(), a, b, c), exact_monomial(a, b, c), 1e-15) << a << b << c;
}

TEST(TetQuadrature, collapsed_rule_is_exact_to_its_degree_and_not_beyond) {
  for (int deg : {2, 4, 6}) {
    const auto rule = tet_rule_collapsed(deg);
    for (int a = 0; a <= deg; ++a)
      for (int b = 0; a + b <= deg; ++b)
        for (int c = 0; a + b + c <= deg; ++c)
          EXPECT_NEAR(integrate(rule, a, b, c), exact_monomial(a, b, c), 1e-15) << deg << ":" << a << b << c;
  }
  // Degree 4 is not exact for every degree-8 monomial (the rule can fail).
  EXPECT_GT(std::abs(integrate(tet_rule_collapsed(4), 8, 0, 0) - exact_monomial(8, 0, 0)), 1e-8);
}

TEST(TetShapeFunctions, partition_of_unity_and_nodal_interpolation) {
  const Eigen::Vector3d ref[10] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {.5, 0, 0},
                                   {.5, .5, 0}, {0, .5, 0}, {0, 0, .5}, {.5, 0, .5}, {0, .5, .5}};
  Eigen::VectorXd n;
  Eigen::MatrixXd dn;
  for (int a = 0; a < 10; ++a) {
    shape_functions(ElementType::tet10, ref[a], n, dn);
    for (int b = 0; b < 10; ++b) EXPECT_NEAR(n[b], a == b ? 1.0 : 0.0, 1e-15);
    EXPECT_NEAR(dn.colwise().sum().norm(), 0.0, 1e-14);
  }
}

class ElementMatrices : public ::testing::TestWithParam<ElementType> {};

TEST_P(ElementMatrices, rigid_modes_are_stress_free_and_mass_is_rho_v) {
  const ElementType type = GetParam();
  std::vector<Eigen::Vector3d> x = {{0.1, 0, 0}, {1.2, 0.1, 0}, {0.2, 0.9, 0.1}, {0.3, 0.2, 1.1}};
  if (type == ElementType::tet10)
    for (const auto& e : kTet10Edges) x.push_back(0.5 * (x[e[0]] + x[e[1]]));
  const Material steel{2.06e11, 0.3, 7850};
  Eigen::MatrixXd ke, me;
  element_matrices(type, x.data(), steel, ke, me, 1);
  const int npe = nodes_per_element(type);
  const double vol = (x[1] - x[0]).cross(x[2] - x[0]).dot(x[3] - x[0]) / 6;
  for (int d = 0; d < 6; ++d) {
    Eigen::VectorXd r(3 * npe);
    for (int a = 0; a < npe; ++a) {
      Eigen::Vector3d u = d < 3 ? Eigen::Vector3d::Unit(d) : Eigen::Vector3d(Eigen::Vector3d::Unit(d - 3).cross(x[a]));
      r.segment<3>(3 * a) = u;
    }
    EXPECT_LT((ke * r).norm(), 1e-6 * ke.norm() * r.norm()) << "rigid mode " << d;
    if (d < 3) {
      EXPECT_NEAR(r.dot(me * r), steel.density_kg_per_m3 * vol, 1e-9 * steel.density_kg_per_m3 * vol);
    }
  }
  EXPECT_LT((ke - ke.transpose()).norm(), 1e-12 * ke.norm());
  // Six zero eigenvalues, the rest positive.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(ke);
  EXPECT_LT(std::abs(es.eigenvalues()[5]), 1e-8 * es.eigenvalues().maxCoeff());
  EXPECT_GT(es.eigenvalues()[6], 1e-6 * es.eigenvalues().maxCoeff());
}

TEST_P(ElementMatrices, inverted_element_is_rejected_with_its_label) {
  const ElementType type = GetParam();
  std::vector<Eigen::Vector3d> x = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}};  // negative volume
  if (type == ElementType::tet10)
    for (const auto& e : kTet10Edges) x.push_back(0.5 * (x[e[0]] + x[e[1]]));
  Eigen::MatrixXd ke, me;
  try {
    element_matrices(type, x.data(), Material{1e9, 0.3, 1000}, ke, me, 42);
    FAIL() << "no error";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("element 42"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("inverted"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Tet, ElementMatrices, ::testing::Values(ElementType::tet4, ElementType::tet10));

}  // namespace
}  // namespace pdrig::sim::fem
