// Cavity/wall surface extraction: the boundary faces on a node set of a box face must tile
// that face (area = lx ly), point out of the solid, carry ids 1..T one-to-one with the STL
// facets and the ID map rows; contact forces routed through the ids keep force and moment.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "sim/fem/wall_surface.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::sim::fem {
namespace {

class WallSurfaceTest : public ::testing::TestWithParam<ElementType> {};

TEST_P(WallSurfaceTest, box_face_is_tiled_outward_with_one_id_per_triangle) {
  const Mesh mesh = make_box_mesh(0.2, 0.1, 0.05, 4, 2, 1, GetParam());
  const WallSurface s = extract_wall_surface(mesh, "z1");
  EXPECT_EQ(s.nodes_per_face, GetParam() == ElementType::tet4 ? 3 : 6);
  ASSERT_EQ(s.wall.triangles.size(), 4u * 2u * 2u);  // two triangles per cell face
  double area = 0;
  for (std::size_t t = 0; t < s.wall.triangles.size(); ++t) {
    const auto& tr = s.wall.triangles[t];
    const Eigen::Vector3d n = (s.wall.vertices_m[tr[1]] - s.wall.vertices_m[tr[0]])
                                  .cross(s.wall.vertices_m[tr[2]] - s.wall.vertices_m[tr[0]]);
    EXPECT_GT(n.z(), 0) << t;  // out of the solid
    area += 0.5 * n.norm();
    EXPECT_EQ(s.wall.element_ids[t], static_cast<int>(t + 1));
    EXPECT_EQ(s.triangle_of_id(s.wall.element_ids[t]), t);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(s.vertex_node[tr[k]], s.face_nodes[t][k]);
  }
  EXPECT_NEAR(area, 0.2 * 0.1, 1e-15);
  EXPECT_THROW(s.triangle_of_id(0), std::out_of_range);
  EXPECT_THROW(extract_wall_surface(mesh, "nope"), MeshError);
}

TEST_P(WallSurfaceTest, stl_facets_and_id_map_rows_correspond) {
  test::TempDir dir;
  const Mesh mesh = make_box_mesh(0.2, 0.1, 0.05, 2, 1, 1, GetParam());
  const WallSurface s = extract_wall_surface(mesh, "x1");
  write_wall_stl(s, "cavity", dir / "w.stl", dir / "w.csv", mesh);
  std::ifstream stl(dir / "w.stl");
  std::string line;
  std::vector<Eigen::Vector3d> first_vertices;
  int vcount = 0;
  while (std::getline(stl, line)) {
    std::istringstream is(line);
    std::string w;
    is >> w;
    if (w == "vertex") {
      Eigen::Vector3d p;
      is >> p.x() >> p.y() >> p.z();
      if (vcount++ % 3 == 0) first_vertices.push_back(p);
    }
  }
  ASSERT_EQ(first_vertices.size(), s.wall.triangles.size());
  std::ifstream csv(dir / "w.csv");
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("element_id,triangle,volume_element,face,node_1", 0), 0u);
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    std::istringstream is(line);
    std::string tok;
    std::getline(is, tok, ',');
    EXPECT_EQ(std::stoi(tok), s.wall.element_ids[rows]);
    for (int k = 0; k < 4; ++k) std::getline(is, tok, ',');  // triangle, volume element, face, node_1
    // node_1 is the label of the triangle's first vertex: the STL facet's first vertex.
    const long label = std::stol(tok);
    const int node = static_cast<int>(label - 1);  // box mesh labels are index + 1
    EXPECT_LT((mesh.nodes_m[node] - first_vertices[rows]).norm(), 1e-12);
    ++rows;
  }
  EXPECT_EQ(rows, s.wall.triangles.size());
}

TEST_P(WallSurfaceTest, contact_forces_by_element_id_keep_force_and_moment) {
  const Mesh mesh = make_box_mesh(0.2, 0.1, 0.05, 2, 1, 1, GetParam());
  const WallSurface s = extract_wall_surface(mesh, "z0");
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * mesh.node_count());
  Eigen::Vector3d f_in = Eigen::Vector3d::Zero(), m_in = f_in;
  for (int id : s.wall.element_ids) {
    const auto& tr = s.wall.triangles[s.triangle_of_id(id)];
    const Eigen::Vector3d p = 0.2 * s.wall.vertices_m[tr[0]] + 0.5 * s.wall.vertices_m[tr[1]] + 0.3 * s.wall.vertices_m[tr[2]];
    const ContactLoad c{p, Eigen::Vector3d(0.1 * id, -1.0, 2.0 + id)};
    add_wall_contact_forces(s, mesh, id, std::span(&c, 1), f);
    f_in += c.force_n;
    m_in += p.cross(c.force_n);
  }
  Eigen::Vector3d f_out = Eigen::Vector3d::Zero(), m_out = f_out;
  for (std::size_t i = 0; i < mesh.node_count(); ++i) {
    f_out += f.segment<3>(3 * i);
    m_out += mesh.nodes_m[i].cross(Eigen::Vector3d(f.segment<3>(3 * i)));
  }
  EXPECT_LT((f_out - f_in).norm(), 1e-12 * f_in.norm());
  EXPECT_LT((m_out - m_in).norm(), 1e-12 * m_in.norm());
}

INSTANTIATE_TEST_SUITE_P(Tet, WallSurfaceTest, ::testing::Values(ElementType::tet4, ElementType::tet10));

}  // namespace
}  // namespace pdrig::sim::fem
