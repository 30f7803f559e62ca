#include "sim/fem/load_mapping.hpp"

#include <stdexcept>

namespace pdrig::sim::fem {

TriangleFrame triangle_frame(const Eigen::Vector3d& pi, const Eigen::Vector3d& pj, const Eigen::Vector3d& pk) {
  const Eigen::Vector3d e1 = pj - pi, e2 = pk - pi;
  const Eigen::Vector3d c = e1.cross(e2);
  const double scale = e1.squaredNorm() + e2.squaredNorm();
  if (!(c.norm() > 1e-12 * scale) || !(e1.norm() > 0))
    throw std::invalid_argument("triangle_frame: degenerate triangle (zero area)");
  TriangleFrame f;
  f.origin_m = pi;
  const Eigen::Vector3d x = e1.normalized(), n = c.normalized();
  const Eigen::Vector3d y = n.cross(x);
  f.lambda.row(0) = x.transpose();
  f.lambda.row(1) = y.transpose();
  f.lambda.row(2) = n.transpose();
  return f;
}

Eigen::Vector3d area_coordinates(const TriangleFrame& f, const Eigen::Vector3d& pj, const Eigen::Vector3d& pk,
                                 const Eigen::Vector3d& p) {
  // Local 2-D: P_i = (0,0), P_j = (xj, 0), P_k = (xk, yk); p projected (z dropped).
  const Eigen::Vector3d lj = f.to_local(pj), lk = f.to_local(pk), lp = f.to_local(p);
  const double xj = lj.x(), xk = lk.x(), yk = lk.y();
  const double area2 = xj * yk;  // twice the area
  const double l_k = lp.y() / yk;
  const double l_j = (lp.x() * yk - lp.y() * xk) / area2;
  return {1 - l_j - l_k, l_j, l_k};
}

std::vector<Eigen::Vector3d> equivalent_nodal_forces(std::span<const Eigen::Vector3d> nodes,
                                                     std::span<const ContactLoad> contacts) {
  if (nodes.size() != 3 && nodes.size() != 6)
    throw std::invalid_argument("equivalent_nodal_forces: a wall element has 3 or 6 nodes, got " +
                                std::to_string(nodes.size()));
  const TriangleFrame f = triangle_frame(nodes[0], nodes[1], nodes[2]);
  std::vector<Eigen::Vector3d> local(nodes.size(), Eigen::Vector3d::Zero());
  for (const auto& c : contacts) {
    const Eigen::Vector3d l = area_coordinates(f, nodes[1], nodes[2], c.point_m);
    const Eigen::Vector3d fl = f.vector_to_local(c.force_n);
    if (nodes.size() == 3) {
      for (int a = 0; a < 3; ++a) local[a] += l[a] * fl;
    } else {
      for (int a = 0; a < 3; ++a) local[a] += l[a] * (2 * l[a] - 1) * fl;
      local[3] += 4 * l[0] * l[1] * fl;
      local[4] += 4 * l[1] * l[2] * fl;
      local[5] += 4 * l[2] * l[0] * fl;
    }
  }
  std::vector<Eigen::Vector3d> out(nodes.size());
  for (std::size_t a = 0; a < nodes.size(); ++a) out[a] = f.vector_to_global(local[a]);
  return out;
}

}  // namespace pdrig::sim::fem
