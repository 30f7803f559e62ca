#pragma once
// Uniform grid over the wall mesh in the body frame, for the wall-candidate search of the
// list builds: each triangle sits in every cell that its bounding box, grown by the
// largest contact reach (radius plus skin), touches, so a particle's candidates are the
// triangles of the one cell holding its centre. Units: m. Built once per mesh and skin;
// const queries may run concurrently.
#include <array>
#include <span>
#include <vector>

#include "sim/dem/vec3.hpp"
#include "sim/dem/wall_mesh.hpp"

namespace pdrig::sim::dem {

class TriangleGrid {
 public:
  bool built() const { return n_[0] != 0; }
  void clear() { n_ = {0, 0, 0}; }
  /// Cells of at least `min_cell` (grown to keep the grid within 4e6 cells); triangles
  /// grown by `reach_m`.
  void build(const WallMesh& mesh, double reach_m, double min_cell_m);
  /// The cell holding x, or -1 outside the grid.
  long long cell_of(const Vec3& x) const;
  std::span<const int> triangles_in(long long cell) const {
    return {tri_.data() + offset_[cell], tri_.data() + offset_[cell + 1]};
  }

 private:
  Vec3 lo_ = Vec3::Zero();
  double cell_ = 0;
  std::array<int, 3> n_{0, 0, 0};
  std::vector<int> offset_, tri_;  // CSR by cell
};

}  // namespace pdrig::sim::dem
