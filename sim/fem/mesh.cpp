#include "sim/fem/mesh.hpp"

#include <algorithm>
#include <sstream>
#include <unordered_map>

#include "sim/fem/tet_element.hpp"

namespace pdrig::sim::fem {

const char* element_type_name(ElementType t) { return t == ElementType::tet4 ? "tet4" : "tet10"; }

namespace {
template <class Map>
std::string set_names(const Map& m) {
  std::string s;
  for (const auto& [name, _] : m) s += (s.empty() ? "" : ", ") + name;
  return s.empty() ? "(none)" : s;
}
}  // namespace

const std::vector<int>& Mesh::node_set(const std::string& name) const {
  auto it = node_sets.find(name);
  if (it == node_sets.end())
    throw MeshError(source + ": no node set '" + name + "' (node sets: " + set_names(node_sets) + ")");
  return it->second;
}

const std::vector<int>& Mesh::element_set(const std::string& name) const {
  auto it = element_sets.find(name);
  if (it == element_sets.end())
    throw MeshError(source + ": no element set '" + name + "' (element sets: " + set_names(element_sets) + ")");
  return it->second;
}

void validate(const Mesh& mesh) {
  const int npe = nodes_per_element(mesh.type);
  if (mesh.connectivity.size() % npe != 0)
    throw MeshError(mesh.source + ": connectivity size is not a multiple of " + std::to_string(npe));
  if (mesh.element_count() == 0) throw MeshError(mesh.source + ": mesh has no volume elements");
  const long n = static_cast<long>(mesh.node_count());
  std::vector<Eigen::Vector3d> x(npe);
  Eigen::VectorXd sf;
  Eigen::MatrixXd dn;
  auto label = [&](std::size_t e) { return e < mesh.element_labels.size() ? mesh.element_labels[e] : long(e + 1); };
  // Vertices and the stiffness points: where a curved or inverted element shows a sign change.
  std::vector<Eigen::Vector3d> probes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& q : tet_rule_degree2()) probes.push_back(q.xi);
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const int* c = mesh.element(e);
    for (int a = 0; a < npe; ++a) {
      if (c[a] < 0 || c[a] >= n) {
        std::ostringstream os;
        os << mesh.source << ": element " << label(e) << " refers to a node that does not exist";
        throw MeshError(os.str());
      }
      x[a] = mesh.nodes_m[c[a]];
    }
    const double h = (x[1] - x[0]).norm() + (x[2] - x[0]).norm() + (x[3] - x[0]).norm();
    Eigen::Matrix<double, Eigen::Dynamic, 3> xe(npe, 3);
    for (int a = 0; a < npe; ++a) xe.row(a) = x[a].transpose();
    if (mesh.type == ElementType::tet10) {
      for (int k = 0; k < 6; ++k) {
        const Eigen::Vector3d& a = x[kTet10Edges[k][0]];
        const Eigen::Vector3d& b = x[kTet10Edges[k][1]];
        if ((x[4 + k] - 0.5 * (a + b)).norm() > 0.25 * (b - a).norm()) {
          std::ostringstream os;
          os << mesh.source << ": element " << label(e) << ": mid-side node " << (5 + k)
             << " is far from the midpoint of its edge (wrong node order for a 10-node tetrahedron?)";
          throw MeshError(os.str());
        }
      }
    }
    for (const auto& p : probes) {
      shape_functions(mesh.type, p, sf, dn);
      const double det = (xe.transpose() * dn).determinant();
      if (!(det > 1e-10 * h * h * h)) {
        std::ostringstream os;
        os << mesh.source << ": element " << label(e) << (det < 0 ? " is inverted" : " is degenerate")
           << " (Jacobian determinant " << det << " at reference point " << p.transpose() << ")";
        throw MeshError(os.str());
      }
    }
  }
}

double volume_m3(const Mesh& mesh) {
  const int npe = nodes_per_element(mesh.type);
  Eigen::VectorXd sf;
  Eigen::MatrixXd dn;
  double v = 0;
  Eigen::Matrix<double, Eigen::Dynamic, 3> xe(npe, 3);
  // det J is cubic in xi for a (curved) Tet10: a degree-3 rule integrates it exactly.
  const auto rule = mesh.type == ElementType::tet10 ? tet_rule_collapsed(3) : tet_rule_degree2();
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    for (int a = 0; a < npe; ++a) xe.row(a) = mesh.nodes_m[mesh.element(e)[a]].transpose();
    for (const auto& q : rule) {
      shape_functions(mesh.type, q.xi, sf, dn);
      v += q.weight * (xe.transpose() * dn).determinant();
    }
  }
  return v;
}

Mesh to_tet10(const Mesh& in) {
  if (in.type != ElementType::tet4) throw MeshError(in.source + ": to_tet10 needs a tet4 mesh");
  Mesh out = in;
  out.type = ElementType::tet10;
  out.connectivity.clear();
  std::unordered_map<long long, int> mid;
  const long long n0 = static_cast<long long>(in.node_count());
  long next_label = in.node_labels.empty() ? n0 : *std::max_element(in.node_labels.begin(), in.node_labels.end());
  for (std::size_t e = 0; e < in.element_count(); ++e) {
    const int* c = in.element(e);
    for (int a = 0; a < 4; ++a) out.connectivity.push_back(c[a]);
    for (const auto& edge : kTet10Edges) {
      int a = c[edge[0]], b = c[edge[1]];
      if (a > b) std::swap(a, b);
      const long long key = a * n0 + b;
      auto [it, inserted] = mid.try_emplace(key, static_cast<int>(out.nodes_m.size()));
      if (inserted) {
        out.nodes_m.push_back(0.5 * (in.nodes_m[a] + in.nodes_m[b]));
        out.node_labels.push_back(++next_label);
      }
      out.connectivity.push_back(it->second);
    }
  }
  // A mid-side node belongs to a node set when both its edge ends do.
  for (auto& [name, set] : out.node_sets) {
    std::vector<char> in_set(out.node_count(), 0);
    for (int i : set) in_set[i] = 1;
    for (const auto& [key, m] : mid)
      if (in_set[key / n0] && in_set[key % n0]) set.push_back(m);
    std::sort(set.begin(), set.end());
  }
  return out;
}

Mesh make_box_mesh(double lx, double ly, double lz, int nx, int ny, int nz, ElementType type) {
  if (!(lx > 0 && ly > 0 && lz > 0) || nx < 1 || ny < 1 || nz < 1)
  {
    std::ostringstream os;
    os << "make_box_mesh: lengths " << lx << " x " << ly << " x " << lz << " m, cells " << nx << " x " << ny
       << " x " << nz << ": lengths must be > 0 and cell counts >= 1";
    throw MeshError(os.str());
  }
  Mesh m;
  m.type = ElementType::tet4;
  m.source = "box mesh";
  auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        m.nodes_m.emplace_back(lx * i / nx, ly * j / ny, lz * k / nz);
        m.node_labels.push_back(m.node_labels.size() + 1);
      }
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& p : perms) {
          int ijk[3] = {i, j, k};
          int t[4];
          t[0] = id(ijk[0], ijk[1], ijk[2]);
          for (int s = 0; s < 3; ++s) {
            ijk[p[s]] += 1;
            t[s + 1] = id(ijk[0], ijk[1], ijk[2]);
          }
          const Eigen::Vector3d &a = m.nodes_m[t[0]], &b = m.nodes_m[t[1]], &c = m.nodes_m[t[2]], &d = m.nodes_m[t[3]];
          if ((b - a).cross(c - a).dot(d - a) < 0) std::swap(t[1], t[2]);
          m.connectivity.insert(m.connectivity.end(), t, t + 4);
          m.element_labels.push_back(m.element_labels.size() + 1);
        }
  const double tol = 1e-9 * std::max({lx, ly, lz});
  for (int i = 0; i < static_cast<int>(m.node_count()); ++i) {
    const auto& p = m.nodes_m[i];
    if (p.x() < tol) m.node_sets["x0"].push_back(i);
    if (p.x() > lx - tol) m.node_sets["x1"].push_back(i);
    if (p.y() < tol) m.node_sets["y0"].push_back(i);
    if (p.y() > ly - tol) m.node_sets["y1"].push_back(i);
    if (p.z() < tol) m.node_sets["z0"].push_back(i);
    if (p.z() > lz - tol) m.node_sets["z1"].push_back(i);
  }
  std::vector<int> all(m.element_count());
  for (std::size_t e = 0; e < all.size(); ++e) all[e] = static_cast<int>(e);
  m.element_sets["all"] = all;
  return type == ElementType::tet10 ? to_tet10(m) : m;
}

}  // namespace pdrig::sim::fem
