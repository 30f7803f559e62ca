// Annular plate by Gmsh's built-in kernel: four quarter arcs per circle, plane surface with a
// hole, extruded in layers (see plate_mesh.hpp).
#include "sim/fem/plate_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/fem/gmsh_session.hpp"

namespace pdrig::sim::fem {

namespace {

int circle_loop(double r, double size) {
  namespace geo = gmsh::model::geo;
  const int c = geo::addPoint(0, 0, 0, size);
  int p[4];
  for (int i = 0; i < 4; ++i) p[i] = geo::addPoint(r * std::cos(i * M_PI / 2), r * std::sin(i * M_PI / 2), 0, size);
  std::vector<int> arcs;
  for (int i = 0; i < 4; ++i) arcs.push_back(geo::addCircleArc(p[i], c, p[(i + 1) % 4]));
  return geo::addCurveLoop(arcs);
}

}  // namespace

void detail::add_named_group(int dim, const std::vector<int>& tags, const std::string& name) {
  const int g = gmsh::model::addPhysicalGroup(dim, tags);
  gmsh::model::setPhysicalName(dim, g, name);
}

Mesh make_annular_plate_mesh(const AnnularPlateSpec& s) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("annular plate: " + what); };
  if (!(s.inner_radius_m > 0)) bad("inner_radius_m = " + std::to_string(s.inner_radius_m) + ": must be > 0");
  if (!(s.outer_radius_m > s.inner_radius_m)) bad("outer_radius_m must exceed inner_radius_m");
  if (!(s.thickness_m > 0)) bad("thickness_m = " + std::to_string(s.thickness_m) + ": must be > 0");
  if (!(s.size_m > 0)) bad("size_m = " + std::to_string(s.size_m) + ": must be > 0");
  if (s.inner_size_m < 0) bad("inner_size_m = " + std::to_string(s.inner_size_m) + ": must be >= 0");
  if (s.layers < 1) bad("layers = " + std::to_string(s.layers) + ": must be >= 1");

  Mesh mesh;
  const std::string source = "annular plate b=" + std::to_string(s.inner_radius_m) + " a=" +
                             std::to_string(s.outer_radius_m) + " h=" + std::to_string(s.thickness_m);
  {
    detail::GmshSession session;
    namespace geo = gmsh::model::geo;
    gmsh::model::add("annular_plate");
    const int outer = circle_loop(s.outer_radius_m, s.size_m);
    const int inner = circle_loop(s.inner_radius_m, s.inner_size_m > 0 ? s.inner_size_m : s.size_m);
    const int surface = geo::addPlaneSurface({outer, inner});
    gmsh::vectorpair out;
    geo::extrude({{2, surface}}, 0, 0, s.thickness_m, out, {s.layers}, {}, false);
    geo::synchronize();
    int volume = -1;
    for (const auto& [dim, tag] : out)
      if (dim == 3) volume = tag;
    detail::add_named_group(3, {volume}, "plate");
    // Faces by bounding box: the cylinders r = b and r = a, the planes z = 0 and z = h.
    const double e = 1e-6 * s.outer_radius_m, a = s.outer_radius_m, b = s.inner_radius_m, h = s.thickness_m;
    auto faces_in = [&](double x0, double y0, double z0, double x1, double y1, double z1) {
      gmsh::vectorpair dt;
      gmsh::model::getEntitiesInBoundingBox(x0, y0, z0, x1, y1, z1, dt, 2);
      std::vector<int> tags;
      for (const auto& p : dt) tags.push_back(p.second);
      return tags;
    };
    detail::add_named_group(2, faces_in(-b - e, -b - e, -e, b + e, b + e, h + e), "inner");
    detail::add_named_group(2, faces_in(-a - e, -a - e, -e, a + e, a + e, e), "bottom");
    detail::add_named_group(2, faces_in(-a - e, -a - e, h - e, a + e, a + e, h + e), "top");
    {
      auto all = faces_in(-a - e, -a - e, -e, a + e, a + e, h + e);
      const auto in = faces_in(-b - e, -b - e, -e, b + e, b + e, h + e);
      const auto bot = faces_in(-a - e, -a - e, -e, a + e, a + e, e);
      const auto top = faces_in(-a - e, -a - e, h - e, a + e, a + e, h + e);
      std::vector<int> rim;
      for (int t : all)
        if (std::find(in.begin(), in.end(), t) == in.end() && std::find(bot.begin(), bot.end(), t) == bot.end() &&
            std::find(top.begin(), top.end(), t) == top.end())
          rim.push_back(t);
      detail::add_named_group(2, rim, "outer");
    }
    gmsh::model::mesh::generate(3);
    detail::GmshSession::check(source + ": meshing");
    if (s.type == ElementType::tet10) {
      gmsh::model::mesh::setOrder(2);
      detail::GmshSession::check(source + ": second-order elements");
    }
    mesh = detail::mesh_from_gmsh_model(source);
  }
  validate(mesh);
  return mesh;
}

}  // namespace pdrig::sim::fem
