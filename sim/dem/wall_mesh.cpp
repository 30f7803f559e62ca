#include "sim/dem/wall_mesh.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace pdrig::sim::dem {

void WallMesh::validate(const std::string& where) const {
  if (element_ids.size() != triangles.size())
    throw std::runtime_error(where + ": " + std::to_string(element_ids.size()) + " element ids for " +
                             std::to_string(triangles.size()) + " triangles");
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int v : triangles[t])
      if (v < 0 || static_cast<std::size_t>(v) >= vertices_m.size())
        throw std::runtime_error(where + ": triangle " + std::to_string(t) + " has vertex index " +
                                 std::to_string(v) + " outside 0.." + std::to_string(vertices_m.size() - 1));
    const Vec3& a = vertices_m[triangles[t][0]];
    const Vec3 cr = (vertices_m[triangles[t][1]] - a).cross(vertices_m[triangles[t][2]] - a);
    if (!(cr.norm() > 0))
      throw std::runtime_error(where + ": triangle " + std::to_string(t) + " (element " +
                               std::to_string(element_ids[t]) + ") is degenerate (zero area)");
  }
}

void WallMesh::append(const WallMesh& o) {
  const int off = static_cast<int>(vertices_m.size());
  vertices_m.insert(vertices_m.end(), o.vertices_m.begin(), o.vertices_m.end());
  for (auto t : o.triangles) triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  element_ids.insert(element_ids.end(), o.element_ids.begin(), o.element_ids.end());
}

namespace {

struct VertexKey {
  double x, y, z;
  bool operator<(const VertexKey& o) const {
    if (x != o.x) return x < o.x;
    if (y != o.y) return y < o.y;
    return z < o.z;
  }
};

class MeshBuilder {
 public:
  void add(const std::array<Vec3, 3>& p) {
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      VertexKey key{p[k].x(), p[k].y(), p[k].z()};
      auto [it, inserted] = index_.try_emplace(key, static_cast<int>(mesh_.vertices_m.size()));
      if (inserted) mesh_.vertices_m.push_back(p[k]);
      t[k] = it->second;
    }
    mesh_.element_ids.push_back(static_cast<int>(mesh_.triangles.size()));
    mesh_.triangles.push_back(t);
  }
  WallMesh take() { return std::move(mesh_); }

 private:
  WallMesh mesh_;
  std::map<VertexKey, int> index_;
};

}  // namespace

WallMesh load_stl(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open STL file");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  MeshBuilder b;
  // Binary: 80-byte header, uint32 count, 50 bytes per facet. A binary file may also start
  // with "solid", so the size decides.
  bool binary = false;
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    binary = data.size() == 84 + 50ull * n;
  }
  if (binary) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    for (std::uint32_t f = 0; f < n; ++f) {
      const char* p = data.data() + 84 + 50ull * f + 12;
      std::array<Vec3, 3> v;
      for (int k = 0; k < 3; ++k) {
        float xyz[3];
        std::memcpy(xyz, p + 12 * k, 12);
        v[k] = Vec3(xyz[0], xyz[1], xyz[2]);
      }
      b.add(v);
    }
  } else {
    std::istringstream s(data);
    std::string word;
    if (!(s >> word) || word != "solid")
      throw std::runtime_error(file.string() + ": not an STL file (neither binary size nor 'solid' header)");
    std::array<Vec3, 3> v;
    int k = 0;
    std::size_t line_guess = 0;
    while (s >> word) {
      if (word == "vertex") {
        double x, y, z;
        if (!(s >> x >> y >> z))
          throw std::runtime_error(file.string() + ": bad vertex after facet " + std::to_string(line_guess));
        if (k >= 3) throw std::runtime_error(file.string() + ": facet " + std::to_string(line_guess) + " has more than 3 vertices");
        v[k++] = Vec3(x, y, z);
      } else if (word == "endloop") {
        if (k != 3) throw std::runtime_error(file.string() + ": facet " + std::to_string(line_guess) + " has " + std::to_string(k) + " vertices, expected 3");
        b.add(v);
        k = 0;
        ++line_guess;
      }
    }
  }
  WallMesh m = b.take();
  if (m.triangles.empty()) throw std::runtime_error(file.string() + ": STL file holds no facets");
  m.validate(file.string());
  return m;
}

void write_stl_binary(const WallMesh& mesh, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  char header[80] = {};
  std::snprintf(header, sizeof header, "pdrig wall mesh");
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices_m[t[0]];
    const Vec3 nrm = (mesh.vertices_m[t[1]] - a).cross(mesh.vertices_m[t[2]] - a).normalized();
    float buf[12];
    for (int i = 0; i < 3; ++i) buf[i] = static_cast<float>(nrm[i]);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) buf[3 + 3 * k + i] = static_cast<float>(mesh.vertices_m[t[k]][i]);
    out.write(reinterpret_cast<const char*>(buf), 48);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

WallMesh make_capped_cylinder(double radius_m, double length_m, Vec3 c, int segments, int axial_divisions,
                              bool caps) {
  if (!(radius_m > 0) || !(length_m > 0) || segments < 3 || axial_divisions < 1)
    throw std::runtime_error("capped cylinder: need radius > 0, length > 0, segments >= 3, axial_divisions >= 1");
  WallMesh m;
  const int ring = segments;
  for (int k = 0; k <= axial_divisions; ++k)
    for (int s = 0; s < ring; ++s) {
      const double a = 2.0 * std::numbers::pi * s / ring;
      m.vertices_m.emplace_back(c.x() + radius_m * std::cos(a), c.y() + radius_m * std::sin(a),
                              c.z() + length_m * k / axial_divisions);
    }
  auto vid = [&](int k, int s) { return k * ring + (s % ring); };
  // Tube: normal (b-a)x(c-a) must point inward (towards the axis).
  for (int k = 0; k < axial_divisions; ++k)
    for (int s = 0; s < ring; ++s) {
      m.triangles.push_back({vid(k, s), vid(k + 1, s), vid(k, s + 1)});
      m.triangles.push_back({vid(k, s + 1), vid(k + 1, s), vid(k + 1, s + 1)});
    }
  if (caps) {
    const int c0 = static_cast<int>(m.vertices_m.size());
    m.vertices_m.push_back(c);
    const int c1 = c0 + 1;
    m.vertices_m.push_back(c + Vec3(0, 0, length_m));
    for (int s = 0; s < ring; ++s) m.triangles.push_back({c0, vid(0, s), vid(0, s + 1)});  // normal +z
    for (int s = 0; s < ring; ++s)
      m.triangles.push_back({c1, vid(axial_divisions, s + 1), vid(axial_divisions, s)});  // normal -z
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) m.element_ids.push_back(static_cast<int>(t));
  m.validate("capped cylinder");
  return m;
}

}  // namespace pdrig::sim::dem
