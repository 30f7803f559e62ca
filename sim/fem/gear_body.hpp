#pragma once
// Parametric spur gear body, meshed through the Gmsh C++ API (OpenCASCADE kernel) into Tet4 or
// Tet10. SI units (m). Geometry, gear axis z, body 0 <= z <= face width:
//   pitch radius r_p = module * teeth / 2, root radius r_f = r_p - 1.25 module (ISO 53 profile);
//   teeth as an equivalent rim out to r_p: the tooth band r_f..r_p + module is about half
//   material, which matches the solid 1.25 module band r_f..r_p in mass and near the root in
//   stiffness (true involute teeth are not modelled);
//   rim: r_f - rim_thickness .. r_p over the full face width;
//   hub: bore/2 .. bore/2 + hub_thickness over the full face width;
//   web: between hub and rim, web_thickness thick, centred in z (web = face width: a solid
//   blank);
//   holes (the damper cavities): `count` cylinders of `diameter` through the web, centres on
//   the pitch radius `pitch_radius` at angles 2 pi i / count (hole 0 on +x).
// Named sets (node sets; the volume is element set "gear"): "bore", "rim" (outer cylinder),
// "cavity_<i>" (wall of hole i).
#include <filesystem>
#include <string>

#include "config/params.hpp"
#include "sim/fem/mesh.hpp"

namespace pdrig::sim::fem {

struct GearBodySpec {
  double module_m = 0;
  int teeth = 0;
  double face_width_m = 0;
  double rim_thickness_m = 0;  // radial, below the root circle
  double web_thickness_m = 0;  // axial
  double hub_thickness_m = 0;  // radial, around the bore
  double bore_diameter_m = 0;
  int hole_count = 0;
  double hole_diameter_m = 0;
  double hole_pitch_radius_m = 0;
  double mesh_size_m = 0;  // largest element size
  ElementType element = ElementType::tet10;

  double pitch_radius_m() const { return module_m * teeth / 2; }
  double root_radius_m() const { return pitch_radius_m() - 1.25 * module_m; }
  double rim_inner_radius_m() const { return root_radius_m() - rim_thickness_m; }
  double hub_outer_radius_m() const { return bore_diameter_m / 2 + hub_thickness_m; }
  bool solid_web() const { return web_thickness_m >= face_width_m; }
  /// Throws std::invalid_argument naming the field: positive sizes, hub inside rim, web no
  /// thicker than the face, holes inside the web (inside bore..root for a solid blank) and
  /// not overlapping each other.
  void check() const;
  /// Volume of the body [m^3]: rim + hub + web annuli minus the holes.
  double volume_m3() const;
};

/// Reads a gear description: {"description" (optional text), "gear": {"module_m", "teeth", "face_width_m", "rim_thickness_m",
/// "web_thickness_m", "hub_thickness_m", "bore_diameter_m", "teeth_model": "equivalent_rim",
/// "holes": {"count", "diameter_m", "pitch_radius_m"}}, "mesh": {"size_m", "element":
/// "tet4"|"tet10"}}. Unknown keys are rejected; errors name the file and key.
GearBodySpec gear_body_from_params(const config::Params& root);
GearBodySpec load_gear_body(const std::filesystem::path& json_file);

/// Meshes the body; when msh_out is not empty Gmsh also writes its .msh (v4.1) there.
/// Throws MeshError if Gmsh fails.
Mesh make_gear_body_mesh(const GearBodySpec& spec, const std::filesystem::path& msh_out = {});

}  // namespace pdrig::sim::fem
