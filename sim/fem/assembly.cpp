#include "sim/fem/assembly.hpp"

#include <algorithm>
#include <cassert>
#include <sstream>

namespace pdrig::sim::fem {

DofMap DofMap::fix_nodes(std::size_t node_count, const std::vector<int>& fixed_nodes) {
  DofMap d;
  d.free_of_full.assign(3 * node_count, 0);
  for (int n : fixed_nodes)
    for (int i = 0; i < 3; ++i) d.free_of_full.at(3 * static_cast<std::size_t>(n) + i) = -1;
  for (std::size_t k = 0; k < d.free_of_full.size(); ++k)
    if (d.free_of_full[k] == 0) {
      d.free_of_full[k] = static_cast<int>(d.full_of_free.size());
      d.full_of_free.push_back(static_cast<int>(k));
    }
  return d;
}

Eigen::VectorXd DofMap::expand(const Eigen::Ref<const Eigen::VectorXd>& free) const {
  Eigen::VectorXd full = Eigen::VectorXd::Zero(full_count());
  for (std::size_t i = 0; i < full_of_free.size(); ++i) full[full_of_free[i]] = free[i];
  return full;
}

std::vector<NodeSpring> bearing_springs(const Mesh& mesh, const std::vector<int>& bore, double kr, double ka,
                                        const Eigen::Vector3d& p0, const Eigen::Vector3d& axis) {
  if (bore.empty()) throw MeshError(mesh.source + ": bearing springs need at least one bore node");
  if (!(kr >= 0) || !(ka >= 0)) {
    std::ostringstream os;
    os << "bearing stiffness: radial " << kr << " N/m, axial " << ka << " N/m: both must be >= 0";
    throw std::invalid_argument(os.str());
  }
  const Eigen::Vector3d a = axis.normalized();
  std::vector<NodeSpring> out;
  const double n = static_cast<double>(bore.size());
  for (int node : bore) {
    Eigen::Vector3d r = mesh.nodes_m.at(node) - p0;
    r -= r.dot(a) * a;
    if (r.norm() < 1e-12) throw MeshError(mesh.source + ": bore node on the bearing axis has no radial direction");
    r.normalize();
    out.push_back({node, (2 * kr / n) * r * r.transpose() + (ka / n) * a * a.transpose()});
  }
  return out;
}

namespace {

// Lower-triangle CSC pattern of the free DOFs from the node graph, values zero.
SparseMatrix make_pattern(const Mesh& mesh, const DofMap& dofs) {
  const std::size_t nn = mesh.node_count();
  const int npe = nodes_per_element(mesh.type);
  std::vector<std::vector<int>> adj(nn);
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const int* c = mesh.element(e);
    for (int a = 0; a < npe; ++a)
      for (int b = 0; b < npe; ++b) adj[c[a]].push_back(c[b]);
  }
  for (auto& v : adj) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  const int n = static_cast<int>(dofs.free_count());
  std::vector<int> outer(n + 1, 0);
  std::vector<int> inner;
  inner.reserve(static_cast<std::size_t>(n) * 50);
  // Column j (free DOF of node B, axis i): rows are free DOFs >= j of neighbour nodes. Free
  // numbering is monotone in full numbering, so walking neighbours in order keeps rows sorted.
  for (int j = 0; j < n; ++j) {
    const int full_j = dofs.full_of_free[j];
    const int node = full_j / 3;
    for (int nb : adj[node])
      for (int k = 0; k < 3; ++k) {
        const int r = dofs.free_of_full[3 * nb + k];
        if (r >= j) inner.push_back(r);
      }
    outer[j + 1] = static_cast<int>(inner.size());
  }
  SparseMatrix m(n, n);
  m.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), m.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), m.innerIndexPtr());
  std::fill(m.valuePtr(), m.valuePtr() + inner.size(), 0.0);
  return m;
}

inline double& entry(SparseMatrix& m, int row, int col) {
  int* begin = m.innerIndexPtr() + m.outerIndexPtr()[col];
  int* end = m.innerIndexPtr() + m.outerIndexPtr()[col + 1];
  int* it = std::lower_bound(begin, end, row);
  assert(it != end && *it == row);
  return m.valuePtr()[it - m.innerIndexPtr()];
}

}  // namespace

SystemMatrices assemble(const Mesh& mesh, const Material& material, const DofMap& dofs,
                        const std::function<void(std::size_t, std::size_t)>& progress) {
  material.check();
  if (dofs.full_count() != 3 * mesh.node_count())
    throw MeshError(mesh.source + ": DOF map does not match the mesh node count");
  SystemMatrices s;
  s.dofs = dofs;
  s.stiffness = make_pattern(mesh, dofs);
  s.mass = s.stiffness;
  const int npe = nodes_per_element(mesh.type);
  std::vector<Eigen::Vector3d> x(npe);
  std::vector<int> g(3 * npe);
  Eigen::MatrixXd ke, me;
  const std::size_t ne = mesh.element_count();
  for (std::size_t e = 0; e < ne; ++e) {
    const int* c = mesh.element(e);
    for (int a = 0; a < npe; ++a) {
      x[a] = mesh.nodes_m[c[a]];
      for (int i = 0; i < 3; ++i) g[3 * a + i] = dofs.free_of_full[3 * c[a] + i];
    }
    const long label = e < mesh.element_labels.size() ? mesh.element_labels[e] : long(e + 1);
    element_matrices(mesh.type, x.data(), material, ke, me, label);
    for (int q = 0; q < 3 * npe; ++q) {
      const int col = g[q];
      if (col < 0) continue;
      for (int p = 0; p < 3 * npe; ++p) {
        const int row = g[p];
        if (row < col) continue;
        const double kv = ke(p, q), mv = me(p, q);
        // Same pattern, so the same offset serves both matrices.
        double& kref = entry(s.stiffness, row, col);
        kref += kv;
        (&s.mass.valuePtr()[0])[&kref - s.stiffness.valuePtr()] += mv;
      }
    }
    if (progress && (e % 4096 == 0 || e + 1 == ne)) progress(e + 1, ne);
  }
  return s;
}

void add_springs(SystemMatrices& s, const std::vector<NodeSpring>& springs) {
  for (const auto& sp : springs)
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) {
        const int r = s.dofs.free_of_full.at(3 * static_cast<std::size_t>(sp.node) + i);
        const int c = s.dofs.free_of_full.at(3 * static_cast<std::size_t>(sp.node) + k);
        if (r < 0 || c < 0 || r < c) continue;
        entry(s.stiffness, r, c) += sp.stiffness_n_per_m(i, k);
      }
}

Eigen::VectorXd symmetric_product(const SparseMatrix& lower, const Eigen::Ref<const Eigen::VectorXd>& x) {
  return lower.selfadjointView<Eigen::Lower>() * x;
}

}  // namespace pdrig::sim::fem
