#include "sim/fem/vtk_writer.hpp"

#include <fstream>

namespace pdrig::sim::fem {

void write_vtk(const Mesh& mesh, const std::vector<NodeField>& fields, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw MeshError(path.string() + ": cannot write VTK file");
  out.precision(10);
  out << "# vtk DataFile Version 3.0\npdrig sim/fem mode shapes\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << mesh.node_count() << " double\n";
  for (const auto& p : mesh.nodes_m) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  const int npe = nodes_per_element(mesh.type);
  out << "CELLS " << mesh.element_count() << " " << mesh.element_count() * (npe + 1) << "\n";
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    out << npe;
    for (int a = 0; a < npe; ++a) out << " " << mesh.element(e)[a];
    out << "\n";
  }
  out << "CELL_TYPES " << mesh.element_count() << "\n";
  const int vtk_type = mesh.type == ElementType::tet4 ? 10 : 24;
  for (std::size_t e = 0; e < mesh.element_count(); ++e) out << vtk_type << "\n";
  if (!fields.empty()) out << "POINT_DATA " << mesh.node_count() << "\n";
  for (const auto& f : fields) {
    if (static_cast<std::size_t>(f.values.size()) != 3 * mesh.node_count())
      throw MeshError("write_vtk: field " + f.name + " does not have 3 values per node");
    out << "VECTORS " << f.name << " double\n";
    for (std::size_t i = 0; i < mesh.node_count(); ++i)
      out << f.values[3 * i] << " " << f.values[3 * i + 1] << " " << f.values[3 * i + 2] << "\n";
  }
  if (!out) throw MeshError(path.string() + ": VTK write failed");
}

}  // namespace pdrig::sim::fem
