#pragma once
// Annular plate meshed by Gmsh (C++ API): the annulus b <= r <= a in the plane z = 0 is
// triangulated with target size `size_m`, then extruded to thickness h in `layers` layers;
// each prism is split into three tetrahedra (Gmsh's extrusion without recombination), so
// the mesh is structured through the thickness and free in the plane; a smaller size at the
// inner edge resolves a clamp there. Tet10 mid-side nodes
// lie on the circular edges. Node sets: "inner" (r = b face), "outer" (r = a face), "top",
// "bottom". Used by the plate verification (Leissa) and anyone needing a thin disk.
#include "sim/fem/mesh.hpp"

namespace pdrig::sim::fem {

struct AnnularPlateSpec {
  double inner_radius_m = 0;
  double outer_radius_m = 0;
  double thickness_m = 0;
  double size_m = 0;        // in-plane element size at the outer edge
  double inner_size_m = 0;  // in-plane size at the inner edge (0: size_m); graded in between
  int layers = 2;     // elements through the thickness
  ElementType type = ElementType::tet10;
};

/// Throws std::invalid_argument for bad dimensions, MeshError if Gmsh fails.
Mesh make_annular_plate_mesh(const AnnularPlateSpec& spec);

}  // namespace pdrig::sim::fem
