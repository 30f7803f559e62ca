#pragma once
// Legacy VTK (ASCII, UNSTRUCTURED_GRID) output of a mesh with one displacement vector field
// per mode shape, for ParaView. Tet10 is VTK_QUADRATIC_TETRA (its node order is C3D10's).
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/fem/mesh.hpp"

namespace pdrig::sim::fem {

struct NodeField {
  std::string name;         // e.g. "mode_1_1651.6Hz"
  Eigen::VectorXd values;   // 3 per node (full DOF order)
};

void write_vtk(const Mesh& mesh, const std::vector<NodeField>& fields, const std::filesystem::path& path);

}  // namespace pdrig::sim::fem
