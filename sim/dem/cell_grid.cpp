// Linked cells over the particles; model in cell_grid.hpp.
#include "sim/dem/cell_grid.hpp"

#include <algorithm>

namespace pdrig::sim::dem {

CellGrid CellGrid::around(const std::vector<Vec3>& points, double min_cell, const PeriodicAxis& z) {
  CellGrid g;
  g.periodic_z = z.on;
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (points.empty()) lo = hi = Vec3::Zero();
  // Keep the cell count bounded for sparse systems (cells never smaller than asked).
  double cell = min_cell;
  const Vec3 ext = (hi - lo).cwiseMax(Vec3::Constant(cell));
  while ((ext.x() / cell + 1) * (ext.y() / cell + 1) * (ext.z() / cell + 1) > 8.0 * points.size() + 1000) cell *= 1.26;
  g.cell = g.cell_z = cell;
  g.lo = lo;
  for (int k = 0; k < 3; ++k) g.n[k] = std::max(1, static_cast<int>(std::floor((hi[k] - lo[k]) / cell)) + 1);
  if (z.on) {
    g.n[2] = std::max(1, static_cast<int>(std::floor(z.length_m / cell)));
    if (g.n[2] < 3) g.n[2] = 1;  // too short for 3 cells: one cell, searched all along z
    g.lo.z() = z.lo_m;
    g.cell_z = z.length_m / g.n[2];
  }
  return g;
}

void CellGrid::bin(const std::vector<Vec3>& points) {
  const std::size_t np = points.size();
  const long long nc = count();
  std::vector<int> cell_of(np);
  start.assign(nc + 1, 0);
  items.resize(np);
  for (std::size_t i = 0; i < np; ++i) {
    cell_of[i] = flat(coords(points[i]));
    ++start[cell_of[i] + 1];
  }
  for (long long c = 0; c < nc; ++c) start[c + 1] += start[c];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < np; ++i) items[fill[cell_of[i]]++] = static_cast<int>(i);
}

int CellGrid::neighbour_cells(const std::array<int, 3>& c, int (&out)[27]) const {
  // A periodic z has one cell or at least three (around()), so no cell is listed twice.
  const int zr = periodic_z && n[2] == 1 ? 0 : 1;
  int count = 0;
  for (int dz = -zr; dz <= zr; ++dz) {
    int cz = c[2] + dz;
    if (periodic_z) {
      cz = wrap_cell(cz, n[2]);
    } else if (cz < 0 || cz >= n[2]) {
      continue;
    }
    for (int dy = -1; dy <= 1; ++dy) {
      const int cy = c[1] + dy;
      if (cy < 0 || cy >= n[1]) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int cx = c[0] + dx;
        if (cx < 0 || cx >= n[0]) continue;
        out[count++] = (cz * n[1] + cy) * n[0] + cx;
      }
    }
  }
  return count;
}

}  // namespace pdrig::sim::dem
