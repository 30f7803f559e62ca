#pragma once
// Accumulates Gamma by component (wall_gamma.hpp, which states the model) over the
// instants of a run from the DEM wall mesh and the gear motion. O(vertices) per instant.
// Not thread-safe (one meter per run). Units: SI.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "sim/coupling/damper_subsystem.hpp"
#include "sim/coupling/wall_gamma.hpp"
#include "sim/dem/wall_mesh.hpp"

namespace pdrig::sim::coupling {

class WallGammaMeter {
 public:
  /// walls: the DEM wall mesh at rest, in the DEM frame's axes; axis_origin_m: the frame's
  /// axis origin (the gear axis); nominal_speed_rad_per_s: omega_n; gravity_m_per_s2:
  /// inertial (only its magnitude in the x-y plane is used); friction: mu >= 0.
  WallGammaMeter(const dem::WallMesh& walls, const Eigen::Vector3d& axis_origin_m, double nominal_speed_rad_per_s,
                 const Eigen::Vector3d& gravity_m_per_s2, double friction);
  /// One instant of the motion g (rigid gear motion with GearMotion::wall_elastic_* when the
  /// DEM frame follows the rigid part of the elastic motion) and, when the walls deform, the
  /// vertices' elastic accelerations (3 per vertex, x, y, z in vertex order, gear-fixed axes;
  /// null when they do not). Throws std::invalid_argument for a size other than 3 x vertices.
  void add(const GearMotion& g, const Eigen::VectorXd* vertex_elastic_m_per_s2 = nullptr);
  /// nullopt before the first add().
  std::optional<WallGamma> result() const;

 private:
  std::vector<Eigen::Vector2d> p_;   // vertex positions from the axis origin, x-y
  std::vector<double> weight_;       // a third of the area of each vertex's triangles
  double total_weight_ = 0;
  Eigen::Vector2d e_r_ = Eigen::Vector2d::UnitX();
  WallGamma out_;
  double omega_n_ = 0;
  Eigen::Vector3d sum_sq_ = Eigen::Vector3d::Zero();  // weighted sums of squares r, t, z
};

}  // namespace pdrig::sim::coupling
