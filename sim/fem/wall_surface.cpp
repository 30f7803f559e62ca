#include "sim/fem/wall_surface.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace pdrig::sim::fem {

namespace {

// Faces of a positive-volume tetrahedron, ordered so the normal points out of it.
constexpr int kFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};

int tet10_edge_node(int a, int b) {
  for (int e = 0; e < 6; ++e)
    if ((kTet10Edges[e][0] == a && kTet10Edges[e][1] == b) || (kTet10Edges[e][0] == b && kTet10Edges[e][1] == a))
      return 4 + e;
  return -1;
}

}  // namespace

std::size_t WallSurface::triangle_of_id(int id) const {
  // Ids are 1..T in triangle order.
  if (id < 1 || static_cast<std::size_t>(id) > wall.element_ids.size())
    throw std::out_of_range("wall element id " + std::to_string(id) + " is not on this surface (1.." +
                            std::to_string(wall.element_ids.size()) + ")");
  return static_cast<std::size_t>(id - 1);
}

WallSurface extract_wall_surface(const Mesh& mesh, const std::string& set_name) {
  const auto& set = mesh.node_set(set_name);
  std::vector<char> in_set(mesh.node_count(), 0);
  for (int i : set) in_set[i] = 1;
  // Boundary faces: vertex triples that occur in exactly one element.
  std::map<std::array<int, 3>, int> count;
  const std::size_t ne = mesh.element_count();
  for (std::size_t e = 0; e < ne; ++e) {
    const int* c = mesh.element(e);
    for (const auto& f : kFaces) {
      std::array<int, 3> key{c[f[0]], c[f[1]], c[f[2]]};
      std::sort(key.begin(), key.end());
      ++count[key];
    }
  }
  struct Found {
    long label;
    int face;
    std::size_t element;
  };
  std::vector<Found> found;
  const bool quadratic = mesh.type == ElementType::tet10;
  for (std::size_t e = 0; e < ne; ++e) {
    const int* c = mesh.element(e);
    for (int fi = 0; fi < 4; ++fi) {
      const auto& f = kFaces[fi];
      if (!in_set[c[f[0]]] || !in_set[c[f[1]]] || !in_set[c[f[2]]]) continue;
      if (quadratic && (!in_set[c[tet10_edge_node(f[0], f[1])]] || !in_set[c[tet10_edge_node(f[1], f[2])]] ||
                        !in_set[c[tet10_edge_node(f[2], f[0])]]))
        continue;
      std::array<int, 3> key{c[f[0]], c[f[1]], c[f[2]]};
      std::sort(key.begin(), key.end());
      if (count[key] != 1) continue;
      found.push_back({e < mesh.element_labels.size() ? mesh.element_labels[e] : long(e + 1), fi, e});
    }
  }
  if (found.empty())
    throw MeshError(mesh.source + ": node set '" + set_name + "' covers no boundary face of the mesh");
  std::sort(found.begin(), found.end(),
            [](const Found& a, const Found& b) { return a.label != b.label ? a.label < b.label : a.face < b.face; });
  WallSurface s;
  s.nodes_per_face = quadratic ? 6 : 3;
  std::unordered_map<int, int> vertex_of_node;
  for (std::size_t t = 0; t < found.size(); ++t) {
    const int* c = mesh.element(found[t].element);
    const auto& f = kFaces[found[t].face];
    std::array<int, 6> fn{-1, -1, -1, -1, -1, -1};
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      fn[k] = c[f[k]];
      auto [it, inserted] = vertex_of_node.try_emplace(fn[k], static_cast<int>(s.wall.vertices_m.size()));
      if (inserted) {
        s.wall.vertices_m.push_back(mesh.nodes_m[fn[k]]);
        s.vertex_node.push_back(fn[k]);
      }
      tri[k] = it->second;
    }
    if (quadratic)
      for (int k = 0; k < 3; ++k) fn[3 + k] = c[tet10_edge_node(f[k], f[(k + 1) % 3])];
    s.wall.triangles.push_back(tri);
    s.wall.element_ids.push_back(static_cast<int>(t + 1));
    s.face_nodes.push_back(fn);
    s.volume_element_label.push_back(found[t].label);
    s.volume_face.push_back(found[t].face);
  }
  return s;
}

void write_wall_stl(const WallSurface& s, const std::string& name, const std::filesystem::path& stl,
                    const std::filesystem::path& map_csv, const Mesh& mesh) {
  std::ofstream out(stl);
  if (!out) throw MeshError(stl.string() + ": cannot write STL");
  out.precision(12);
  out << "solid " << name << "\n";
  for (const auto& t : s.wall.triangles) {
    const Eigen::Vector3d &a = s.wall.vertices_m[t[0]], &b = s.wall.vertices_m[t[1]], &c = s.wall.vertices_m[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    out << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
    for (const auto* p : {&a, &b, &c}) out << "      vertex " << p->x() << " " << p->y() << " " << p->z() << "\n";
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << name << "\n";
  if (!out) throw MeshError(stl.string() + ": STL write failed");
  std::ofstream csv(map_csv);
  if (!csv) throw MeshError(map_csv.string() + ": cannot write ID map");
  csv << "element_id,triangle,volume_element,face";
  for (int k = 0; k < s.nodes_per_face; ++k) csv << ",node_" << (k + 1);
  csv << "\n";
  auto label = [&](int n) { return mesh.node_labels.empty() ? long(n + 1) : mesh.node_labels[n]; };
  for (std::size_t t = 0; t < s.wall.triangles.size(); ++t) {
    csv << s.wall.element_ids[t] << "," << t << "," << s.volume_element_label[t] << "," << s.volume_face[t];
    for (int k = 0; k < s.nodes_per_face; ++k) csv << "," << label(s.face_nodes[t][k]);
    csv << "\n";
  }
  if (!csv) throw MeshError(map_csv.string() + ": ID map write failed");
}

void add_wall_contact_forces(const WallSurface& s, const Mesh& mesh, int id, std::span<const ContactLoad> contacts,
                             Eigen::VectorXd& f) {
  const std::size_t t = s.triangle_of_id(id);
  if (static_cast<std::size_t>(f.size()) != 3 * mesh.node_count())
    throw std::invalid_argument("add_wall_contact_forces: force vector has " + std::to_string(f.size()) +
                                " entries, expected 3 per mesh node (" + std::to_string(3 * mesh.node_count()) + ")");
  std::vector<Eigen::Vector3d> x(s.nodes_per_face);
  for (int k = 0; k < s.nodes_per_face; ++k) x[k] = mesh.nodes_m[s.face_nodes[t][k]];
  const auto nodal = equivalent_nodal_forces(x, contacts);
  for (int k = 0; k < s.nodes_per_face; ++k) f.segment<3>(3 * s.face_nodes[t][k]) += nodal[k];
}

}  // namespace pdrig::sim::fem
