// Triangle grid of the wall-candidate search; model in triangle_grid.hpp.
#include "sim/dem/triangle_grid.hpp"

#include <algorithm>
#include <cmath>

#include "sim/dem/cell_grid.hpp"

namespace pdrig::sim::dem {

void TriangleGrid::build(const WallMesh& mesh, double reach_m, double min_cell_m) {
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (const Vec3& v : mesh.vertices_m) { lo = lo.cwiseMin(v); hi = hi.cwiseMax(v); }
  lo -= Vec3::Constant(reach_m);
  hi += Vec3::Constant(reach_m);
  double cell = std::max(min_cell_m, 1e-9);
  const Vec3 ext = hi - lo;
  while ((ext.x() / cell + 1) * (ext.y() / cell + 1) * (ext.z() / cell + 1) > 4e6) cell *= 1.26;
  cell_ = cell;
  lo_ = lo;
  for (int d = 0; d < 3; ++d) n_[d] = std::max(1, static_cast<int>(std::ceil(ext[d] / cell)));
  const long long nc = static_cast<long long>(n_[0]) * n_[1] * n_[2];
  std::vector<std::vector<int>> cells(nc);
  for (std::size_t t = 0; t < mesh.size(); ++t) {
    const auto& tv = mesh.triangles[t];
    Vec3 a = mesh.vertices_m[tv[0]].cwiseMin(mesh.vertices_m[tv[1]]).cwiseMin(mesh.vertices_m[tv[2]]);
    Vec3 b = mesh.vertices_m[tv[0]].cwiseMax(mesh.vertices_m[tv[1]]).cwiseMax(mesh.vertices_m[tv[2]]);
    a -= Vec3::Constant(reach_m);
    b += Vec3::Constant(reach_m);
    std::array<int, 3> c0, c1;
    for (int d = 0; d < 3; ++d) {
      c0[d] = std::clamp(static_cast<int>(std::floor((a[d] - lo[d]) / cell)), 0, n_[d] - 1);
      c1[d] = std::clamp(static_cast<int>(std::floor((b[d] - lo[d]) / cell)), 0, n_[d] - 1);
    }
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x)
          cells[(static_cast<long long>(z) * n_[1] + y) * n_[0] + x].push_back(static_cast<int>(t));
  }
  offset_.assign(nc + 1, 0);
  tri_.clear();
  for (long long c = 0; c < nc; ++c) {
    offset_[c + 1] = offset_[c] + static_cast<int>(cells[c].size());
    tri_.insert(tri_.end(), cells[c].begin(), cells[c].end());
  }
}

long long TriangleGrid::cell_of(const Vec3& x) const {
  std::array<int, 3> c;
  for (int d = 0; d < 3; ++d) {
    c[d] = floor_int((x[d] - lo_[d]) / cell_);
    if (c[d] < 0 || c[d] >= n_[d]) return -1;
  }
  return (c[2] * n_[1] + c[1]) * n_[0] + c[0];
}

}  // namespace pdrig::sim::dem
