// Mesh import: .inp round trip, Gmsh .msh against the same mesh exported by gmsh as .inp
// (a real gmsh run, so the Tet10 node permutation is checked against gmsh itself), and the
// errors for unsupported elements, undefined nodes, inverted elements and missing sets.
#include <fstream>

#include <gtest/gtest.h>

#include "sim/fem/mesh_io.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::sim::fem {
namespace {

void write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string error_of(const std::filesystem::path& p) {
  try {
    read_mesh(p);
  } catch (const MeshError& e) {
    return e.what();
  }
  return "";
}

const char* kOneTet10 =
    "*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n4, 0, 0, 1\n5, .5, 0, 0\n6, .5, .5, 0\n7, 0, .5, 0\n"
    "8, 0, 0, .5\n9, .5, 0, .5\n10, 0, .5, .5\n";

TEST(ReadInp, round_trips_a_written_mesh_with_sets) {
  test::TempDir dir;
  const Mesh m = make_box_mesh(0.2, 0.1, 0.05, 2, 2, 1, ElementType::tet10);
  write_inp(m, dir / "box.inp");
  const Mesh r = read_mesh(dir / "box.inp");
  ASSERT_EQ(r.node_count(), m.node_count());
  ASSERT_EQ(r.element_count(), m.element_count());
  EXPECT_EQ(r.type, ElementType::tet10);
  EXPECT_EQ(r.connectivity, m.connectivity);
  for (std::size_t i = 0; i < m.node_count(); ++i) EXPECT_LT((r.nodes_m[i] - m.nodes_m[i]).norm(), 1e-15);
  EXPECT_EQ(r.node_set("x0"), m.node_set("x0"));
  EXPECT_NEAR(volume_m3(r), 0.2 * 0.1 * 0.05, 1e-15);
}

TEST(ReadInp, reads_continuation_lines_generate_and_skips_surface_elements) {
  test::TempDir dir;
  write(dir / "a.inp", std::string("** comment\n") + kOneTet10 +
                           "*ELEMENT, TYPE=CPS3, ELSET=skin\n100, 1, 2, 3\n"
                           "*Element, type=C3D10, elset=solid\n7, 1, 2, 3, 4, 5, 6,\n 7, 8, 9, 10\n"
                           "*NSET, NSET=base, GENERATE\n1, 3, 1\n*NSET,NSET=both\nbase, 4\n*ELSET, ELSET=skin\n100\n");
  const Mesh m = read_mesh(dir / "a.inp");
  EXPECT_EQ(m.element_count(), 1u);
  EXPECT_EQ(m.element_labels[0], 7);
  EXPECT_EQ(m.node_set("base"), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(m.node_set("both"), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(m.element_set("solid"), (std::vector<int>{0}));
  EXPECT_EQ(m.element_sets.count("skin"), 0u);  // only surface elements: dropped
}

TEST(ReadInp, names_unsupported_elements_undefined_nodes_and_inverted_elements) {
  test::TempDir dir;
  write(dir / "hex.inp", std::string(kOneTet10) + "*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n");
  EXPECT_NE(error_of(dir / "hex.inp").find("element type C3D8 is not supported"), std::string::npos)
      << error_of(dir / "hex.inp");
  EXPECT_NE(error_of(dir / "hex.inp").find("hex.inp:12"), std::string::npos) << error_of(dir / "hex.inp");
  write(dir / "node.inp", std::string(kOneTet10) + "*ELEMENT, TYPE=C3D4\n1, 1, 2, 3, 44\n");
  EXPECT_NE(error_of(dir / "node.inp").find("refers to node 44"), std::string::npos) << error_of(dir / "node.inp");
  write(dir / "inv.inp", std::string(kOneTet10) + "*ELEMENT, TYPE=C3D4\n9, 1, 3, 2, 4\n");
  EXPECT_NE(error_of(dir / "inv.inp").find("element 9 is inverted"), std::string::npos) << error_of(dir / "inv.inp");
  write(dir / "flat.inp", "*NODE\n1,0,0,0\n2,1,0,0\n3,0,1,0\n4,1,1,0\n*ELEMENT, TYPE=C3D4\n5, 1, 2, 3, 4\n");
  EXPECT_NE(error_of(dir / "flat.inp").find("element 5 is degenerate"), std::string::npos) << error_of(dir / "flat.inp");
  write(dir / "mid.inp", std::string(kOneTet10) + "*ELEMENT, TYPE=C3D10\n1, 1, 2, 3, 4, 5, 6, 7, 10, 9, 8\n");
  EXPECT_NE(error_of(dir / "mid.inp").find("mid-side node"), std::string::npos) << error_of(dir / "mid.inp");
  write(dir / "set.inp", std::string(kOneTet10) + "*ELEMENT, TYPE=C3D4\n1, 1, 2, 3, 4\n*NSET, NSET=a\n1, 99\n");
  EXPECT_NE(error_of(dir / "set.inp").find("set a refers to node 99"), std::string::npos) << error_of(dir / "set.inp");
  write(dir / "ok.inp", std::string(kOneTet10) + "*ELEMENT, TYPE=C3D4\n1, 1, 2, 3, 4\n*NSET, NSET=a\n1\n");
  try {
    read_mesh(dir / "ok.inp").node_set("bore");
    FAIL();
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("no node set 'bore' (node sets: a)"), std::string::npos) << e.what();
  }
  EXPECT_NE(error_of(dir / "missing.inp").find("cannot open"), std::string::npos);
  write(dir / "x.vtk", "");
  EXPECT_THROW(read_mesh(dir / "x.vtk"), MeshError);
}

TEST(ReadMsh, gives_the_same_tet10_mesh_as_gmsh_own_inp_export) {
  test::TempDir dir;
  write(dir / "b.geo",
        "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 0.1, 0.05, 0.03};\nCylinder(2) = {0.05, 0.025, 0, 0, 0, 0.03, 0.012};\n"
        "BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };\n"
        "Mesh.CharacteristicLengthMax = 0.012;\nMesh.ElementOrder = 2;\nPhysical Volume(\"body\") = {3};\n"
        "Physical Surface(\"hole\") = {Surface In BoundingBox{0.037, 0.012, -1e-6, 0.063, 0.038, 0.030001}};\n"
        "Mesh.SaveGroupsOfNodes = 1;\n");
  test::run_command("cd " + dir.path().string() + " && gmsh -3 b.geo -format msh4 -o b.msh > /dev/null && gmsh -3 b.geo -format inp -o b.inp > /dev/null");
  const Mesh msh = read_mesh(dir / "b.msh");
  const Mesh inp = read_mesh(dir / "b.inp");
  ASSERT_EQ(msh.type, ElementType::tet10);
  ASSERT_EQ(msh.element_count(), inp.element_count());
  ASSERT_EQ(msh.node_count(), inp.node_count());
  // Compare by labels: gmsh writes the same node and element tags to both files.
  std::map<long, int> inp_node;
  for (std::size_t i = 0; i < inp.node_count(); ++i) inp_node[inp.node_labels[i]] = static_cast<int>(i);
  std::map<long, std::size_t> inp_elem;
  for (std::size_t e = 0; e < inp.element_count(); ++e) inp_elem[inp.element_labels[e]] = e;
  for (std::size_t e = 0; e < msh.element_count(); ++e) {
    const std::size_t f = inp_elem.at(msh.element_labels[e]);
    for (int a = 0; a < 10; ++a)
      ASSERT_EQ(msh.node_labels[msh.element(e)[a]], inp.node_labels[inp.element(f)[a]]) << "element " << e << " node " << a;
  }
  EXPECT_NEAR(volume_m3(msh), 0.1 * 0.05 * 0.03 - M_PI * 0.012 * 0.012 * 0.03, 2e-3 * volume_m3(msh));
  EXPECT_GT(msh.node_set("hole").size(), 10u);
  EXPECT_EQ(msh.element_set("body").size(), msh.element_count());
}

TEST(ReadMsh, rejects_other_versions_and_element_types) {
  test::TempDir dir;
  write(dir / "old.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
  EXPECT_NE(error_of(dir / "old.msh").find("format 2.2 is not supported"), std::string::npos) << error_of(dir / "old.msh");
  write(dir / "h.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\nMesh.RecombineAll = 1;\n"
                       "Mesh.Recombine3DAll = 1;\nTransfinite Curve{:} = 2;\nTransfinite Surface{:};\nTransfinite Volume{1};\n");
  test::run_command("cd " + dir.path().string() + " && gmsh -3 h.geo -format msh4 -o h.msh > /dev/null");
  EXPECT_NE(error_of(dir / "h.msh").find("is not supported"), std::string::npos) << error_of(dir / "h.msh");
}

}  // namespace
}  // namespace pdrig::sim::fem
