// Gmsh .msh v4 reader through the Gmsh C++ API, and the extension dispatcher.
#include <algorithm>
#include <fstream>
#include <unordered_map>

#include "sim/fem/gmsh_session.hpp"
#include "sim/fem/mesh_io.hpp"

namespace pdrig::sim::fem {

namespace {

// Gmsh element type codes (gmsh's "Node ordering" documentation).
constexpr int kGmshTet4 = 4, kGmshTet10 = 11;

void check_msh_version(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw MeshError(path.string() + ": cannot open mesh file");
  std::string first, version;
  in >> first >> version;
  if (first != "$MeshFormat")
    throw MeshError(path.string() + ": not a Gmsh .msh file (first line '" + first + "', expected $MeshFormat)");
  if (version.empty() || version[0] != '4')
    throw MeshError(path.string() + ": Gmsh mesh format " + version + " is not supported (expected 4.x)");
}

}  // namespace

Mesh detail::mesh_from_gmsh_model(const std::string& source) {
  Mesh mesh;
  mesh.source = source;
  std::vector<std::size_t> tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false);
  std::unordered_map<std::size_t, int> index;
  index.reserve(tags.size());
  for (std::size_t i = 0; i < tags.size(); ++i) {
    index.emplace(tags[i], static_cast<int>(i));
    mesh.nodes_m.emplace_back(coord[3 * i], coord[3 * i + 1], coord[3 * i + 2]);
    mesh.node_labels.push_back(static_cast<long>(tags[i]));
  }
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> etags, enodes;
  gmsh::model::mesh::getElements(types, etags, enodes, 3, -1);
  bool have = false;
  std::unordered_map<std::size_t, int> element_index;
  for (std::size_t t = 0; t < types.size(); ++t) {
    if (types[t] != kGmshTet4 && types[t] != kGmshTet10) {
      std::string name;
      int dim, order, nn, np;
      std::vector<double> lc;
      gmsh::model::mesh::getElementProperties(types[t], name, dim, order, nn, lc, np);
      throw MeshError(source + ": element type '" + name + "' (Gmsh type " + std::to_string(types[t]) +
                      ") is not supported (volume elements must be 4- or 10-node tetrahedra)");
    }
    const ElementType et = types[t] == kGmshTet4 ? ElementType::tet4 : ElementType::tet10;
    if (have && et != mesh.type) throw MeshError(source + ": mixed 4- and 10-node tetrahedra are not supported");
    mesh.type = et;
    have = true;
    const int npe = nodes_per_element(et);
    for (std::size_t e = 0; e < etags[t].size(); ++e) {
      element_index.emplace(etags[t][e], static_cast<int>(mesh.element_labels.size()));
      mesh.element_labels.push_back(static_cast<long>(etags[t][e]));
      int c[10];
      for (int a = 0; a < npe; ++a) {
        auto it = index.find(enodes[t][e * npe + a]);
        if (it == index.end())
          throw MeshError(source + ": element " + std::to_string(etags[t][e]) + " refers to an undefined node");
        c[a] = it->second;
      }
      // Gmsh's Tet10 edge order is 01 12 20 30 32 31; ours (C3D10) is 01 12 20 03 13 23.
      if (et == ElementType::tet10) std::swap(c[8], c[9]);
      mesh.connectivity.insert(mesh.connectivity.end(), c, c + npe);
    }
  }
  if (!have) throw MeshError(source + ": no tetrahedra in the mesh (was it meshed in 3-D?)");

  // Drop nodes no tetrahedron uses (geometry points such as arc centres, nodes of lower-
  // dimensional entities outside the body): they would leave zero rows in K and M.
  std::vector<int> new_index(mesh.nodes_m.size(), -1);
  for (int c : mesh.connectivity) new_index[c] = 0;
  int kept = 0;
  for (std::size_t i = 0; i < new_index.size(); ++i)
    if (new_index[i] == 0) {
      new_index[i] = kept;
      mesh.nodes_m[kept] = mesh.nodes_m[i];
      mesh.node_labels[kept] = mesh.node_labels[i];
      ++kept;
    }
  if (static_cast<std::size_t>(kept) != new_index.size()) {
    mesh.nodes_m.resize(kept);
    mesh.node_labels.resize(kept);
    for (int& c : mesh.connectivity) c = new_index[c];
    for (auto& [tag, i] : index) i = new_index[i];
  }

  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  for (const auto& [dim, tag] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    if (name.empty()) name = "physical_" + std::to_string(dim) + "d_" + std::to_string(tag);
    std::vector<std::size_t> ntags;
    std::vector<double> nc;
    gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, ntags, nc);
    auto& ns = mesh.node_sets[name];
    for (std::size_t t : ntags)
      if (const int i = index.at(t); i >= 0) ns.push_back(i);
    std::sort(ns.begin(), ns.end());
    ns.erase(std::unique(ns.begin(), ns.end()), ns.end());
    if (dim == 3) {
      std::vector<int> ents;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, ents);
      auto& es = mesh.element_sets[name];
      for (int ent : ents) {
        std::vector<int> ty;
        std::vector<std::vector<std::size_t>> et, en;
        gmsh::model::mesh::getElements(ty, et, en, 3, ent);
        for (const auto& v : et)
          for (std::size_t tg : v) es.push_back(element_index.at(tg));
      }
      std::sort(es.begin(), es.end());
    }
  }
  return mesh;
}

Mesh read_msh(const std::filesystem::path& path) {
  check_msh_version(path);
  Mesh mesh;
  {
    detail::GmshSession session;
    gmsh::open(path.string());
    detail::GmshSession::check(path.string());
    mesh = detail::mesh_from_gmsh_model(path.string());
  }
  validate(mesh);
  return mesh;
}

Mesh read_mesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".inp") return read_inp(path);
  if (ext == ".msh") return read_msh(path);
  throw MeshError(path.string() + ": unknown mesh format '" + ext + "' (expected .inp or .msh)");
}

}  // namespace pdrig::sim::fem
