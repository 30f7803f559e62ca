#pragma once
// Volume mesh of the gear body: 4-node (Tet4) or 10-node (Tet10) tetrahedra, node and
// element sets. Coordinates in metres. Internal node order of a Tet10 is the Abaqus/CalculiX
// C3D10 order: vertices 0-3, then mid-side nodes of edges 01, 12, 20, 03, 13, 23
// (the Gmsh reader swaps its last two edge nodes into this order).
#include <array>
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace pdrig::sim::fem {

/// Thrown for bad meshes and bad mesh files; the message names the file, element or set.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ElementType { tet4, tet10 };

inline int nodes_per_element(ElementType t) { return t == ElementType::tet4 ? 4 : 10; }
const char* element_type_name(ElementType t);  // "tet4" | "tet10"

/// Edge (vertex pair) carrying mid-side node 4 + e of a Tet10.
inline constexpr std::array<std::array<int, 2>, 6> kTet10Edges{{{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}}};

struct Mesh {
  ElementType type = ElementType::tet10;
  std::vector<Eigen::Vector3d> nodes_m;           // node index -> position [m]
  std::vector<long> node_labels;                  // node index -> label in the source file
  std::vector<int> connectivity;                  // element e: [e*npe, (e+1)*npe) node indices
  std::vector<long> element_labels;               // element index -> label in the source file
  std::map<std::string, std::vector<int>> node_sets;     // name -> sorted node indices
  std::map<std::string, std::vector<int>> element_sets;  // name -> sorted element indices
  std::string source;                             // file name or generator, for messages

  std::size_t node_count() const { return nodes_m.size(); }
  std::size_t element_count() const { return connectivity.size() / nodes_per_element(type); }
  const int* element(std::size_t e) const { return connectivity.data() + e * nodes_per_element(type); }

  /// Node set by name; throws MeshError listing the sets that exist.
  const std::vector<int>& node_set(const std::string& name) const;
  const std::vector<int>& element_set(const std::string& name) const;
};

/// Checks every element: node indices in range, positive Jacobian at the vertices and
/// integration points (inverted or degenerate elements are rejected, naming the element
/// label and file), Tet10 mid-side nodes near their edge midpoints. Throws MeshError.
void validate(const Mesh& mesh);

/// Total volume [m^3], exact for the element geometry (curved Tet10 included).
double volume_m3(const Mesh& mesh);

/// Tet4 -> Tet10 by inserting straight mid-side nodes (shared between elements).
Mesh to_tet10(const Mesh& tet4);

/// Structured box [0,lx]x[0,ly]x[0,lz] with n{x,y,z} hexahedral cells, each split into six
/// tetrahedra (Kuhn). Node sets "x0", "x1", "y0", "y1", "z0", "z1" on the faces.
Mesh make_box_mesh(double lx_m, double ly_m, double lz_m, int nx, int ny, int nz, ElementType type);

}  // namespace pdrig::sim::fem
