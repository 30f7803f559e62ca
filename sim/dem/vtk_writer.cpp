#include "sim/dem/vtk_writer.hpp"

#include <fstream>
#include <stdexcept>
#include <unordered_map>

namespace pdrig::sim::dem {

namespace {

std::ofstream open(const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot write VTK file");
  out.precision(9);
  return out;
}

void head(std::ofstream& o, std::size_t points, std::size_t verts, std::size_t lines, std::size_t polys) {
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData>\n<Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << verts << "\" NumberOfLines=\""
    << lines << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << polys << "\">\n";
}

template <class F>
void points(std::ofstream& o, std::size_t n, F at) {
  o << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = at(i);
    o << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  o << "</DataArray>\n</Points>\n";
}

void cells(std::ofstream& o, const char* tag, std::size_t n, int per_cell, const std::vector<int>& conn) {
  o << "<" << tag << ">\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (int c : conn) o << c << ' ';
  o << "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 1; i <= n; ++i) o << i * per_cell << ' ';
  o << "\n</DataArray>\n</" << tag << ">\n";
}

}  // namespace

void write_particles_vtp(const Engine& e, const std::filesystem::path& file) {
  auto o = open(file);
  const std::size_t n = e.size();
  head(o, n, n, 0, 0);
  o << "<PointData Scalars=\"radius_m\" Vectors=\"velocity_m_per_s\">\n"
    << "<DataArray type=\"Float64\" Name=\"radius_m\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << e.radius(i) << '\n';
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << e.id(i) << '\n';
  o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity_m_per_s\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << e.velocity(i).x() << ' ' << e.velocity(i).y() << ' ' << e.velocity(i).z() << '\n';
  o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"omega_rad_per_s\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << e.omega(i).x() << ' ' << e.omega(i).y() << ' ' << e.omega(i).z() << '\n';
  o << "</DataArray>\n</PointData>\n";
  points(o, n, [&](std::size_t i) { return e.position(i); });
  std::vector<int> conn(n);
  for (std::size_t i = 0; i < n; ++i) conn[i] = static_cast<int>(i);
  cells(o, "Verts", n, 1, conn);
  o << "</Piece>\n</PolyData>\n</VTKFile>\n";
}

void write_contacts_vtp(const Engine& e, const std::filesystem::path& file) {
  auto o = open(file);
  const std::vector<PairContact> c = e.pair_contacts();
  std::unordered_map<int, std::size_t> idx;
  for (std::size_t i = 0; i < e.size(); ++i) idx[e.id(i)] = i;
  head(o, e.size(), 0, c.size(), 0);
  o << "<CellData Scalars=\"force_n\">\n<DataArray type=\"Float64\" Name=\"force_n\" format=\"ascii\">\n";
  for (const auto& k : c) o << k.force_on_i_n.norm() << '\n';
  o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"force_on_i_n\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& k : c) o << k.force_on_i_n.x() << ' ' << k.force_on_i_n.y() << ' ' << k.force_on_i_n.z() << '\n';
  o << "</DataArray>\n</CellData>\n";
  points(o, e.size(), [&](std::size_t i) { return e.position(i); });
  std::vector<int> conn;
  for (const auto& k : c) {
    conn.push_back(static_cast<int>(idx[k.id_i]));
    conn.push_back(static_cast<int>(idx[k.id_j]));
  }
  cells(o, "Lines", c.size(), 2, conn);
  o << "</Piece>\n</PolyData>\n</VTKFile>\n";
}

void write_walls_vtp(const Engine& e, const std::filesystem::path& file) {
  auto o = open(file);
  const WallMesh& m = e.walls();
  const std::vector<Vec3> v = e.wall_vertices_now();
  head(o, v.size(), 0, 0, m.size());
  o << "<CellData Scalars=\"element_id\">\n<DataArray type=\"Int64\" Name=\"element_id\" format=\"ascii\">\n";
  for (int id : m.element_ids) o << id << '\n';
  o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"force_n\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t t = 0; t < m.size(); ++t) {
    const Vec3 f = t < e.wall_loads().force_n.size() ? e.wall_loads().force_n[t] : Vec3::Zero();
    o << f.x() << ' ' << f.y() << ' ' << f.z() << '\n';
  }
  o << "</DataArray>\n</CellData>\n";
  points(o, v.size(), [&](std::size_t i) { return v[i]; });
  std::vector<int> conn;
  for (const auto& t : m.triangles) conn.insert(conn.end(), t.begin(), t.end());
  cells(o, "Polys", m.size(), 3, conn);
  o << "</Piece>\n</PolyData>\n</VTKFile>\n";
}

}  // namespace pdrig::sim::dem
