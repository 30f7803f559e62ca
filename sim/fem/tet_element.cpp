#include "sim/fem/tet_element.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "config/value_text.hpp"

namespace pdrig::sim::fem {

namespace {

// Gauss-Legendre nodes and weights on [0, 1] (Newton on P_n, Golub-Welsch not needed for n <= 10).
void gauss_legendre_01(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5));
    double dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) p0 = 1;
      dp = n * (z * p1 - p0) / (z * z - 1);
      double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[i] = 0.5 * (1 - z);
    w[i] = 1.0 / ((1 - z * z) * dp * dp);  // 2/((1-z^2)P'^2) on [-1,1], halved for [0,1]
  }
}

struct CachedRule {
  std::vector<QuadraturePoint> points;
  std::vector<Eigen::VectorXd> n;
  std::vector<Eigen::MatrixXd> dn;
};

CachedRule make_cached(ElementType type, std::vector<QuadraturePoint> rule) {
  CachedRule c;
  c.points = std::move(rule);
  for (const auto& q : c.points) {
    Eigen::VectorXd n;
    Eigen::MatrixXd dn;
    shape_functions(type, q.xi, n, dn);
    c.n.push_back(n);
    c.dn.push_back(dn);
  }
  return c;
}

const CachedRule& stiffness_rule(ElementType type) {
  static const CachedRule tet4 = make_cached(ElementType::tet4, {{Eigen::Vector3d(0.25, 0.25, 0.25), 1.0 / 6.0}});
  static const CachedRule tet10 = make_cached(ElementType::tet10, tet_rule_degree2());
  return type == ElementType::tet4 ? tet4 : tet10;
}

const CachedRule& mass_rule(ElementType type) {
  static const CachedRule tet4 = make_cached(ElementType::tet4, tet_rule_degree2());
  static const CachedRule tet10 = make_cached(ElementType::tet10, tet_rule_collapsed(4));
  return type == ElementType::tet4 ? tet4 : tet10;
}

[[noreturn]] void bad_jacobian(long label, double det) {
  std::ostringstream os;
  os << "element " << label << ": Jacobian determinant " << det
     << (det < 0 ? " < 0 (inverted element)" : " ~ 0 (degenerate element)");
  throw MeshError(os.str());
}

}  // namespace

const std::vector<QuadraturePoint>& tet_rule_degree2() {
  static const std::vector<QuadraturePoint> rule = [] {
    const double a = 0.5854101966249685, b = 0.1381966011250105;
    return std::vector<QuadraturePoint>{{Eigen::Vector3d(b, b, b), 1.0 / 24},
                                        {Eigen::Vector3d(a, b, b), 1.0 / 24},
                                        {Eigen::Vector3d(b, a, b), 1.0 / 24},
                                        {Eigen::Vector3d(b, b, a), 1.0 / 24}};
  }();
  return rule;
}

std::vector<QuadraturePoint> tet_rule_collapsed(int degree) {
  if (degree < 0)
    throw std::invalid_argument("tet_rule_collapsed: degree = " + std::to_string(degree) + ": must be >= 0");
  // x = u, y = v (1 - u), z = w (1 - u)(1 - v); Jacobian (1-u)^2 (1-v).
  const int nu = (degree + 3 + 1) / 2, nv = (degree + 2 + 1) / 2, nw = (degree + 1 + 1) / 2;
  std::vector<double> xu, wu, xv, wv, xw, ww;
  gauss_legendre_01(nu, xu, wu);
  gauss_legendre_01(nv, xv, wv);
  gauss_legendre_01(nw, xw, ww);
  std::vector<QuadraturePoint> rule;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
      for (int k = 0; k < nw; ++k) {
        const double u = xu[i], v = xv[j], w = xw[k];
        rule.push_back({Eigen::Vector3d(u, v * (1 - u), w * (1 - u) * (1 - v)),
                        wu[i] * wv[j] * ww[k] * (1 - u) * (1 - u) * (1 - v)});
      }
  return rule;
}

void shape_functions(ElementType type, const Eigen::Vector3d& xi, Eigen::VectorXd& n,
                     Eigen::MatrixXd& dn) {
  const double l[4] = {1 - xi[0] - xi[1] - xi[2], xi[0], xi[1], xi[2]};
  // dL_a/dxi_j
  static const double dl[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  if (type == ElementType::tet4) {
    n.resize(4);
    dn.resize(4, 3);
    for (int a = 0; a < 4; ++a) {
      n[a] = l[a];
      for (int j = 0; j < 3; ++j) dn(a, j) = dl[a][j];
    }
    return;
  }
  n.resize(10);
  dn.resize(10, 3);
  for (int a = 0; a < 4; ++a) {
    n[a] = l[a] * (2 * l[a] - 1);
    for (int j = 0; j < 3; ++j) dn(a, j) = (4 * l[a] - 1) * dl[a][j];
  }
  for (int e = 0; e < 6; ++e) {
    const int a = kTet10Edges[e][0], b = kTet10Edges[e][1];
    n[4 + e] = 4 * l[a] * l[b];
    for (int j = 0; j < 3; ++j) dn(4 + e, j) = 4 * (dl[a][j] * l[b] + l[a] * dl[b][j]);
  }
}

void Material::check() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("material: " + what); };
  if (!(youngs_modulus_pa > 0)) fail("youngs_modulus_pa = " + config::value_text(youngs_modulus_pa) + " Pa: must be > 0");
  if (!(poisson_ratio > -1 && poisson_ratio < 0.5))
    fail("poisson_ratio = " + config::value_text(poisson_ratio) + ": must be in (-1, 0.5)");
  if (!(density_kg_per_m3 > 0)) fail("density_kg_per_m3 = " + config::value_text(density_kg_per_m3) + " kg/m^3: must be > 0");
}

void element_matrices(ElementType type, const Eigen::Vector3d* x, const Material& mat, Eigen::MatrixXd& ke,
                      Eigen::MatrixXd& me, long label) {
  const int npe = nodes_per_element(type);
  const double e = mat.youngs_modulus_pa, nu = mat.poisson_ratio;
  const double lambda = e * nu / ((1 + nu) * (1 - 2 * nu)), mu = e / (2 * (1 + nu));
  Eigen::Matrix<double, Eigen::Dynamic, 3> xe(npe, 3);
  for (int a = 0; a < npe; ++a) xe.row(a) = x[a].transpose();
  // Scale for the degeneracy test: a Jacobian tiny against the edge-length cube is degenerate.
  const double h = (x[1] - x[0]).norm() + (x[2] - x[0]).norm() + (x[3] - x[0]).norm();
  const double det_floor = 1e-10 * h * h * h;

  ke.setZero(3 * npe, 3 * npe);
  me.setZero(3 * npe, 3 * npe);
  const CachedRule& ks = stiffness_rule(type);
  Eigen::MatrixXd g(npe, 3);
  for (std::size_t q = 0; q < ks.points.size(); ++q) {
    const Eigen::Matrix3d j = xe.transpose() * ks.dn[q];  // J_ij = dx_i/dxi_j
    const double det = j.determinant();
    if (!(det > det_floor)) bad_jacobian(label, det);
    g = ks.dn[q] * j.inverse();  // dN_a/dx_j
    const double w = ks.points[q].weight * det;
    for (int a = 0; a < npe; ++a)
      for (int b = 0; b <= a; ++b) {
        const double dot = g.row(a).dot(g.row(b));
        for (int i = 0; i < 3; ++i)
          for (int k = 0; k < 3; ++k) {
            double v = lambda * g(a, i) * g(b, k) + mu * g(a, k) * g(b, i);
            if (i == k) v += mu * dot;
            ke(3 * a + i, 3 * b + k) += w * v;
          }
      }
  }
  const CachedRule& ms = mass_rule(type);
  Eigen::MatrixXd nn = Eigen::MatrixXd::Zero(npe, npe);
  for (std::size_t q = 0; q < ms.points.size(); ++q) {
    const Eigen::Matrix3d j = xe.transpose() * ms.dn[q];
    const double det = j.determinant();
    if (!(det > det_floor)) bad_jacobian(label, det);
    nn.noalias() += (ms.points[q].weight * det * mat.density_kg_per_m3) * ms.n[q] * ms.n[q].transpose();
  }
  for (int a = 0; a < npe; ++a)
    for (int b = 0; b <= a; ++b)
      for (int i = 0; i < 3; ++i) me(3 * a + i, 3 * b + i) = nn(a, b);
  // Fill the upper triangle from the lower one.
  for (int r = 0; r < 3 * npe; ++r)
    for (int c = r + 1; c < 3 * npe; ++c) {
      ke(r, c) = ke(c, r);
      me(r, c) = me(c, r);
    }
}

}  // namespace pdrig::sim::fem
