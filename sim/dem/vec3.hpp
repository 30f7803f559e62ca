#pragma once
// 3-vectors of the DEM engine: Eigen's fixed-size Vector3d (no heap, no alignment demands).
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

namespace pdrig::sim::dem {
using Vec3 = Eigen::Vector3d;
}  // namespace pdrig::sim::dem
