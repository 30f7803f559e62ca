// `pdrig fem mesh` and `pdrig fem surface` end to end on config/fem/paper-gear.json: the
// written meshes read back with the named sets and the analytic body volume (within the
// chord bound of test_gear_body.cpp: Tet10 <= F sum s^4 / (150 R^2)); the cavity STL is
// parsed here independently: one facet per ID-map row, ids 1..T in file order, every corner
// on the hole's cylinder (r = 35 mm from the hole axis, 0 <= z <= 130 mm), normals into the
// cavity (towards the axis), the ID map's corner node labels at the facet's corners, and the
// facets' total area 2 pi R F times the flat-facet factor: between (1 - theta^2 / 6) and 1
// for facet angles theta = s / R <= 0.8 (s = 25 mm).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <gtest/gtest.h>

#include "sim/fem/gear_body.hpp"
#include "sim/fem/mesh_io.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::sim::fem {
namespace {

const std::string kConfig = std::string(PDRIG_SOURCE_DIR) + "/config/fem/paper-gear.json";

std::string pdrig(const std::string& args, int* rc) { return test::run_command(std::string(PDRIG_BINARY) + " " + args + " 2>&1", rc); }

struct Facet {
  Eigen::Vector3d normal;
  std::array<Eigen::Vector3d, 3> v;
};

std::vector<Facet> read_ascii_stl(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<Facet> out;
  std::string word;
  while (in >> word) {
    if (word == "facet") {
      Facet f;
      in >> word >> f.normal.x() >> f.normal.y() >> f.normal.z();
      in >> word >> word;  // outer loop
      for (auto& p : f.v) in >> word >> p.x() >> p.y() >> p.z();
      out.push_back(f);
    }
  }
  return out;
}

TEST(FemMeshCommand, writes_msh_and_inp_with_the_named_sets_and_the_body_volume) {
  test::TempDir dir;
  int rc = 0;
  const std::string out = pdrig("fem mesh --gear " + kConfig + " --out " + (dir / "gear.msh").string() + " --size 0.025 -q", &rc);
  ASSERT_EQ(rc, 0) << out;
  const std::string out4 =
      pdrig("fem mesh --gear " + kConfig + " --out " + (dir / "gear.inp").string() + " --size 0.025 --element tet4 -q", &rc);
  ASSERT_EQ(rc, 0) << out4;
  const GearBodySpec s = load_gear_body(kConfig);
  const Mesh msh = read_mesh(dir / "gear.msh"), inp = read_mesh(dir / "gear.inp");
  EXPECT_EQ(msh.type, ElementType::tet10);
  EXPECT_EQ(inp.type, ElementType::tet4);
  double bound = 0;
  for (double r : {0.15, 0.03, 0.035, 0.035, 0.035, 0.035}) bound += std::pow(0.025, 4) / (150 * r * r) * 0.13;
  EXPECT_LT(std::abs(volume_m3(msh) - s.volume_m3()), bound);
  for (const Mesh* m : {&msh, &inp})
    for (const char* set : {"bore", "rim", "cavity_0", "cavity_1", "cavity_2", "cavity_3"})
      EXPECT_FALSE(m->node_set(set).empty()) << m->source << " " << set;
  // Errors name what is wrong.
  const std::string bad = pdrig("fem mesh --gear " + kConfig + " --out " + (dir / "gear.vtk").string(), &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(bad.find(".msh or .inp"), std::string::npos) << bad;
}

TEST(FemSurfaceCommand, writes_the_cavity_wall_stl_and_its_id_map) {
  test::TempDir dir;
  int rc = 0;
  ASSERT_EQ((pdrig("fem mesh --gear " + kConfig + " --out " + (dir / "gear.msh").string() + " --size 0.025 -q", &rc), rc), 0);
  const std::string out = pdrig("fem surface --mesh " + (dir / "gear.msh").string() + " --set cavity_1 --out " +
                                    (dir / "cavity.stl").string(),
                                &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto facets = read_ascii_stl(dir / "cavity.stl");
  ASSERT_GT(facets.size(), 50u);
  const Mesh mesh = read_mesh(dir / "gear.msh");
  std::unordered_map<long, int> index_of_label;
  for (std::size_t i = 0; i < mesh.node_count(); ++i) index_of_label[mesh.node_labels[i]] = static_cast<int>(i);

  const Eigen::Vector2d axis(0, 0.1);  // hole 1 at 90 degrees, pitch radius 0.10 m
  const double r = 0.035, f = 0.13;
  std::ifstream ids(dir / "cavity.ids.csv");
  std::string line;
  std::getline(ids, line);
  EXPECT_EQ(line.rfind("element_id,triangle,volume_element,face,node_1,node_2,node_3,node_4,node_5,node_6", 0), 0u) << line;
  double area = 0;
  std::size_t row = 0;
  while (std::getline(ids, line)) {
    ASSERT_LT(row, facets.size());
    std::vector<long> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stol(cell));
    ASSERT_EQ(v.size(), 10u) << line;
    EXPECT_EQ(v[0], static_cast<long>(row + 1));  // ids 1..T in file order
    EXPECT_EQ(v[1], static_cast<long>(row));
    const Facet& fc = facets[row];
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d& p = fc.v[c];
      EXPECT_NEAR((p.head<2>() - axis).norm(), r, 1e-9);
      EXPECT_GT(p.z(), -1e-9);
      EXPECT_LT(p.z(), f + 1e-9);
      // The ID map's corner node c sits at facet corner c.
      const auto it = index_of_label.find(v[4 + c]);
      ASSERT_NE(it, index_of_label.end()) << "node label " << v[4 + c];
      EXPECT_LT((mesh.nodes_m[it->second] - p).norm(), 1e-9);
      centroid += p / 3;
    }
    // Into the cavity: towards the hole axis.
    const Eigen::Vector2d inward = axis - centroid.head<2>();
    EXPECT_GT(fc.normal.head<2>().dot(inward.normalized()), 0.9) << "facet " << row;
    area += 0.5 * (fc.v[1] - fc.v[0]).cross(fc.v[2] - fc.v[0]).norm();
    ++row;
  }
  EXPECT_EQ(row, facets.size());
  const double exact = 2 * M_PI * r * f, theta = 0.025 / r;
  EXPECT_LT(area, exact);
  EXPECT_GT(area, exact * (1 - theta * theta / 6));
  std::printf("cavity_1: %zu facets, area %.6e m^2 (cylinder %.6e)\n", facets.size(), area, exact);

  const std::string bad = pdrig("fem surface --mesh " + (dir / "gear.msh").string() + " --set cavity_9 --out " +
                                    (dir / "x.stl").string(),
                                &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(bad.find("cavity_9"), std::string::npos) << bad;
}

}  // namespace
}  // namespace pdrig::sim::fem
