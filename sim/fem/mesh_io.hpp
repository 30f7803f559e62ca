#pragma once
// Mesh import: Abaqus/CalculiX .inp (C3D4 / C3D10, *NODE, *ELEMENT, *NSET, *ELSET with
// GENERATE, *INCLUDE) and Gmsh .msh version 4 (through the Gmsh C++ API). Errors name the
// file and line (or element) and what was expected. Surface and line elements (CPS*, S*,
// T3D*, M3D*; Gmsh 2-D and 1-D elements) are skipped: the body is the tetrahedra. Any other
// volume element type is rejected. Coordinates are taken as metres.
#include <filesystem>

#include "sim/fem/mesh.hpp"

namespace pdrig::sim::fem {

/// Reads .inp or .msh by extension and validates the elements (validate()).
Mesh read_mesh(const std::filesystem::path& path);

Mesh read_inp(const std::filesystem::path& path);

/// Gmsh .msh v4 (ASCII or binary). Physical groups become sets by their name (or
/// "physical_<dim>d_<tag>" when unnamed): every group gives a node set, volume groups also an
/// element set. Tet10 nodes are permuted from Gmsh's order into the internal (C3D10) order.
Mesh read_msh(const std::filesystem::path& path);

/// Writes nodes, C3D4/C3D10 elements (ELSET "body") and every node set as .inp.
void write_inp(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace pdrig::sim::fem
